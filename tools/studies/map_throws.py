"""Write some of a `catchbot region` map's throws to a throws file (test, px, py, pz, vx, vy, vz:
what `catchbot grid --throws` and `catchbot convergence --throws` read), a seeded draw of
--per-verdict throws of each verdict asked for. The throws are drawn again from the map's
seed and speed range (catchbot.region.region_throws: a map's throw i is the same in any map
of that seed), and their launch points are checked against the map's table first, so a
wrong --seed or --speed-range is an error, not another map's throws.

    python tools/studies/map_throws.py docs/region_path_thesis_speed --speed-range 5.2 5.2 \\
        --verdicts caught dropped missed --per-verdict 10 --out map_sample.csv

--all takes every throw of those verdicts instead of a draw; --off-plane only those whose
catch ended off the catch plane (a path map's); --first N only the map's first N throws.
--shuffle writes them in an order drawn from --seed instead of the test order, so that the
throws a `catchbot grid` of the file has run at any moment are a random sample of them.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from catchbot.ballistics import CATCH_PLANE_Y
from catchbot.region import ThrowDistribution, region_throws

LAUNCH_TOLERANCE_M = 1e-5  # the tables keep the launch point to 6 significant digits
SPEED_TOLERANCE_M_S = 1e-4  # and the speed to 4 decimals
OFF_PLANE_M = 1e-3  # m: a catch point this far from the plane is off it


def sample(rows: list[dict], verdicts, per_verdict: int, seed: int) -> list[int]:
    """The test numbers drawn: for each verdict in turn, per_verdict of its rows (all of them
    when it has fewer), by a generator seeded with `seed`, in test order."""
    rng = np.random.default_rng(seed)
    chosen = []
    for verdict in verdicts:
        tests = sorted(int(r["test"]) for r in rows if r["verdict"] == verdict)
        k = min(per_verdict, len(tests))
        chosen += [int(t) for t in rng.choice(tests, size=k, replace=False)] if k else []
    return sorted(chosen)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a map's folder (region.csv or verdicts.csv)")
    parser.add_argument(
        "--speed-range",
        nargs=2,
        type=float,
        default=[3.0, 9.0],
        metavar=("MIN", "MAX"),
        help="the map's --speed-range (default 3 9)",
    )
    parser.add_argument("--map-seed", type=int, default=0, help="the map's --seed (default 0)")
    parser.add_argument("--verdicts", nargs="+", default=["caught", "dropped", "missed"])
    parser.add_argument("--per-verdict", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0, help="of the draw (default 0)")
    parser.add_argument("--all", action="store_true", help="every throw of the verdicts")
    parser.add_argument(
        "--off-plane",
        action="store_true",
        help="only throws whose catch point is off the catch plane",
    )
    parser.add_argument("--first", type=int, help="only the map's first N throws")
    parser.add_argument(
        "--shuffle", action="store_true", help="write the throws in an order drawn from --seed"
    )
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)

    names = ("region.csv", "verdicts.csv")
    path = next((args.folder / n for n in names if (args.folder / n).exists()), None)
    if path is None:
        print(f"map_throws: {args.folder} has no region.csv or verdicts.csv", file=sys.stderr)
        return 2
    with path.open() as f:
        rows = list(csv.DictReader(f))
    if args.per_verdict < 1:
        print(f"map_throws: --per-verdict must be >= 1, got {args.per_verdict}", file=sys.stderr)
        return 2
    if args.first is not None:
        rows = [r for r in rows if int(r["test"]) <= args.first]
    if args.off_plane:
        rows = [
            r
            for r in rows
            if r.get("catch_point_m_1") not in (None, "")
            and abs(float(r["catch_point_m_1"]) - CATCH_PLANE_Y) > OFF_PLANE_M
        ]
    if not rows:
        print("map_throws: no throw of the map is left to choose from", file=sys.stderr)
        return 2
    by_test = {int(r["test"]): r for r in rows}
    throws = region_throws(
        max(by_test), args.map_seed, ThrowDistribution(speed_m_s=tuple(args.speed_range))
    )
    for item in throws:
        row = by_test.get(item.test)
        if row is None:
            continue
        launch = np.array([float(row[f"launch_{a}_m"]) for a in "xyz"])
        speed = float(np.linalg.norm(item.throw.v_WBall))
        if (
            np.abs(launch - np.asarray(item.throw.p_WBall)).max() > LAUNCH_TOLERANCE_M
            or abs(float(row["speed_m_s"]) - speed) > SPEED_TOLERANCE_M_S
        ):
            print(
                f"map_throws: test {item.test} of {path} was not launched where and as fast "
                f"as seed {args.map_seed} and speeds {args.speed_range} put it: not this "
                "map's --seed or --speed-range",
                file=sys.stderr,
            )
            return 2
    chosen = (
        sorted(int(r["test"]) for r in rows if r["verdict"] in args.verdicts)
        if args.all
        else sample(rows, args.verdicts, args.per_verdict, args.seed)
    )
    written = [item for item in throws if item.test in chosen]
    if args.shuffle:
        # A generator of its own, so that the draw above is the same with or without it.
        order = np.random.default_rng([args.seed, 1]).permutation(len(written))
        written = [written[i] for i in order]
    with args.out.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["test", "px", "py", "pz", "vx", "vy", "vz"])
        for item in written:
            writer.writerow(
                [
                    item.test,
                    *[repr(float(x)) for x in item.throw.p_WBall],
                    *[repr(float(x)) for x in item.throw.v_WBall],
                ]
            )
    counts = {v: sum(by_test[t]["verdict"] == v for t in chosen) for v in args.verdicts}
    print(
        f"{len(chosen)} throws of {path} ({', '.join(f'{n} {v}' for v, n in counts.items())}) "
        f"to {args.out}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
