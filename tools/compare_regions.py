"""Compare two `catchbot region` maps (or two `catchbot grid` batches of the same throws)
throw by throw (the same seed: the same throws, a larger map beginning with a smaller one's):
how many each caught, the verdicts that changed, and medians of the impact where both caught.

    python tools/compare_regions.py catchbot_out/region catchbot_out/region_path
    python tools/compare_regions.py catchbot_out/hard catchbot_out/hard_cupped
"""

import argparse
import csv
import json
import sys
from pathlib import Path

from catchbot.region import compare_maps


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=Path,
                        help="a map's folder (its region.csv) or a grid's (its results.csv)")
    parser.add_argument("b", type=Path, help="the other's")
    args = parser.parse_args(argv)
    rows = []
    for folder in (args.a, args.b):
        path = folder / "region.csv"
        if not path.exists():
            path = folder / "results.csv"
        try:
            with path.open() as f:
                rows.append(list(csv.DictReader(f)))
        except OSError as e:
            print(f"compare_regions: cannot read {folder}/region.csv or results.csv "
                  f"({e.strerror})", file=sys.stderr)
            return 2
    result = compare_maps(*rows)
    print(json.dumps({"a": str(args.a), "b": str(args.b), **result}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
