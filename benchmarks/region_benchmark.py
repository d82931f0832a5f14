"""A region map's cost per throw under two scenarios, measured side by side in one run: the
same region throws (Camera, the catch point on the path) run alternately under A and B, each
--rounds times, so that a shared machine's drift falls on both. Prints each round's wall time
per throw, the reached-catch rate, and the ratio B / A; asserts nothing.

    python benchmarks/region_benchmark.py [--throws 100] [--rounds 2] [--workers N]
        [--a YAML] [--b YAML]

The defaults compare the defaults before issue 32 (A: the PD alone, unlimited motors, the
path's first clear point from 0.35 s ahead, the cup not turned, the free-roll fit from one
spread seed) with today's (B): the goal is B at most 1.25 times A.
"""

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from catchbot.batch import run_batch
from catchbot.region import region_throws
from catchbot.scenario import load_scenario

BEFORE = (
    "{arm_feedforward: false, hand_feedforward: false, apply_torque_limits: false, "
    "grasp: {turn_cup: false}, "
    "plan: {path_facing_deg: 0, catch_point: path, path_min_lead_s: 0.35, path_step_s: 0.02, "
    "facing_seeds: 1}}"
)
TODAY = "{plan: {catch_point: path}}"


def one_round(throws, overrides: str, workers: int) -> tuple[float, int, int]:
    """(s of wall time per throw, reached, caught) of the throws under Camera + overrides."""
    scenario = load_scenario("Camera", overrides=overrides)
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        rows = run_batch(throws, scenario, Path(out), workers=workers, progress=False)
        wall = time.perf_counter() - start
    reached = [r for r in rows if r["verdict"] not in ("unreachable", "invalid_throw")]
    return wall / len(rows), len(reached), sum(r["verdict"] == "caught" for r in reached)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throws", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--workers", type=int, default=os.cpu_count())
    parser.add_argument("--a", default=BEFORE, help="YAML overrides of Camera for A")
    parser.add_argument("--b", default=TODAY, help="YAML overrides of Camera for B")
    args = parser.parse_args()
    throws = region_throws(args.throws, seed=0)
    times = {"A": [], "B": []}
    for k in range(args.rounds):
        for name, overrides in (("A", args.a), ("B", args.b)):
            per_throw, reached, caught = one_round(throws, overrides, args.workers)
            times[name].append(per_throw)
            print(
                f"round {k + 1} {name}: {per_throw:.2f} s a throw, {caught} / {reached} reached "
                f"caught ({overrides})",
                flush=True,
            )
    a, b = statistics.mean(times["A"]), statistics.mean(times["B"])
    print(f"time per throw: A {a:.2f} s, B {b:.2f} s, B / A = {b / a:.2f} (goal: at most 1.25)")


if __name__ == "__main__":
    main()
