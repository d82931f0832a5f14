"""Write a map with some of its throws run again: a `catchbot region` map's table (region.csv,
or a docs/region*'s verdicts.csv) and a batch of some of its throws (`catchbot grid --throws`,
made with tools/studies/map_throws.py, say with another contact model), each throw the batch
ran taking the batch's verdict and measurements (catchbot.region.rerun_map), to OUT:
verdicts.csv (the columns docs/region*/verdicts.csv keep), summary.json (the map's summary, and
what it was made from) and the map's figures.

    python tools/studies/merge_map.py docs/region_path_thesis_speed_lead0 hydro_reached \\
        --out docs/region_path_thesis_speed_hydro

Over throws the batch did not run the map's verdicts stand, so the whole is a map of the
batch's settings only where the batch ran every throw those settings could change.
"""

import argparse
import csv
import json
import sys
from pathlib import Path

from catchbot.plots import plot_region
from catchbot.region import RegionMap, rerun_map

#: The columns a docs/region*/verdicts.csv keeps: what the maps, their figures and the tools
#: read.
VERDICT_COLUMNS = [
    "test",
    "verdict",
    "target_x",
    "target_h",
    "target_0",
    "target_1",
    "speed_m_s",
    "elevation_deg",
    "launch_x_m",
    "launch_y_m",
    "launch_z_m",
    "cross_t_s",
    "cross_x_m",
    "cross_h_m",
    "catch_time_s",
    "catch_point_m_0",
    "catch_point_m_1",
    "catch_point_m_2",
    "catch_orientation_shortfall_deg",
    "first_touch",
]


def _table(folder: Path, names) -> tuple[Path, list[dict]]:
    path = next((folder / n for n in names if (folder / n).exists()), None)
    if path is None:
        raise FileNotFoundError(f"{folder} has no {' or '.join(names)}")
    with path.open() as f:
        return path, list(csv.DictReader(f))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("map", type=Path, help="a map's folder (region.csv or verdicts.csv)")
    parser.add_argument("batch", type=Path, help="a batch's folder (results.csv)")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    try:
        map_path, map_rows = _table(args.map, ("region.csv", "verdicts.csv"))
        batch_path, batch_rows = _table(args.batch, ("results.csv",))
        rows = rerun_map(map_rows, batch_rows)
    except (OSError, ValueError) as e:
        print(f"merge_map: {e}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    with (args.out / "verdicts.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=VERDICT_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    region = RegionMap(rows)
    summary = region.summary()
    del summary["wall_time_s"]  # two runs' parts: no one wall time
    summary["made_from"] = {
        "map": str(map_path),
        "batch": str(batch_path),
        "throws_run_again": len(batch_rows),
    }
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    figures = plot_region(region, args.out)
    print(
        f"{len(rows)} throws ({len(batch_rows)} from {batch_path}): {summary['caught']} "
        f"caught, {summary['area_m2_at_95']} m^2 at >= 95 %; {args.out}/verdicts.csv, "
        f"summary.json, {', '.join(p.name for p in figures)}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
