"""Compare two `catchbot region` maps throw by throw (the same seed: the same throws, a
larger map beginning with a smaller one's): how many each caught, and the verdicts that
changed.

    python tools/compare_regions.py catchbot_out/region catchbot_out/region_path
"""

import argparse
import csv
import json
import sys
from pathlib import Path

from catchbot.region import compare_maps


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=Path, help="a map's folder (its region.csv)")
    parser.add_argument("b", type=Path, help="the other's")
    args = parser.parse_args(argv)
    rows = []
    for folder in (args.a, args.b):
        try:
            with (folder / "region.csv").open() as f:
                rows.append(list(csv.DictReader(f)))
        except OSError as e:
            print(f"compare_regions: cannot read {folder}/region.csv ({e.strerror})",
                  file=sys.stderr)
            return 2
    result = compare_maps(*rows)
    print(json.dumps({"a": str(args.a), "b": str(args.b), **result}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
