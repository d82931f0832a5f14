"""Compare two `catchbot region` maps (or two `catchbot grid` batches of the same throws)
throw by throw (the same seed: the same throws, a larger map beginning with a smaller one's):
how many each caught, the verdicts that changed, and medians of the impact where both caught.
Given more than two folders (or --table), a markdown table of all of them side by side.

    python tools/studies/compare_regions.py catchbot_out/region catchbot_out/region_path
    python tools/studies/compare_regions.py docs/region docs/region_path
    python tools/studies/compare_regions.py catchbot_out/hard catchbot_out/hard_cupped
    python tools/studies/compare_regions.py --table catchbot_out/hard catchbot_out/hard_*

--over: the second folder is a batch of some of the first map's throws run again (`catchbot
grid --throws` of them, say with another contact model); each throw it lacks keeps the map's
row, so the two are compared as whole maps, areas included.
"""

import argparse
import csv
import json
import sys
from pathlib import Path

from catchbot.region import compare_maps, compare_table, rerun_map


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "folders",
        type=Path,
        nargs="+",
        metavar="FOLDER",
        help="two or more maps' folders (region.csv), grids' (results.csv) or "
        "docs/region*'s (verdicts.csv)",
    )
    parser.add_argument(
        "--table",
        action="store_true",
        help="a markdown table of them all (the default for three or more)",
    )
    parser.add_argument(
        "--over",
        action="store_true",
        help="the second re-ran some of the first map's throws: compare whole "
        "maps, the throws it lacks keeping the map's rows",
    )
    args = parser.parse_args(argv)
    if args.over and len(args.folders) != 2:
        print(
            "compare_regions: --over takes two folders, a map and a batch of its throws",
            file=sys.stderr,
        )
        return 2
    if len(args.folders) < 2:
        print("compare_regions: give at least two folders", file=sys.stderr)
        return 2
    rows = []
    for folder in args.folders:
        # A map's own table, a grid's, or the per-throw verdicts kept in docs/region*/.
        names = ("region.csv", "results.csv", "verdicts.csv")
        path = next((folder / n for n in names if (folder / n).exists()), folder / names[0])
        try:
            with path.open() as f:
                rows.append(list(csv.DictReader(f)))
        except OSError as e:
            print(
                f"compare_regions: cannot read {folder}/region.csv, results.csv or "
                f"verdicts.csv ({e.strerror})",
                file=sys.stderr,
            )
            return 2
    if args.table or len(rows) > 2:
        print(compare_table({folder.name: r for folder, r in zip(args.folders, rows)}))
        return 0
    if args.over:
        rows[1] = rerun_map(*rows)
    result = compare_maps(*rows)
    print(json.dumps({"a": str(args.folders[0]), "b": str(args.folders[1]), **result}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
