"""A region map's cost per throw under two scenarios, measured side by side in one run: the
same region throws (Camera, the catch point on the path) run alternately under A and B, each
--rounds times, so that a shared machine's drift falls on both. Prints each round's wall time
and its workers' CPU time per throw (the CPU time is what a shared machine's other work does not
inflate), the reached-catch rate, and the ratios B / A; asserts nothing.

    python benchmarks/region_benchmark.py [--throws 100] [--rounds 2] [--workers N]
        [--a YAML] [--b YAML]

The defaults compare the defaults before issue 32 (A: the PD alone, unlimited motors, the
path's first clear point from 0.35 s ahead, the cup not turned, the free-roll fit from one
spread seed, every seed tried, the body welded) with today's (B): the goal is B at most 1.25
times A.
"""

import argparse
import os
import resource
import statistics
import tempfile
import time
from pathlib import Path

from catchbot.batch import default_executor, run_batch
from catchbot.region import region_throws
from catchbot.scenario import load_scenario

BEFORE = (
    "{arm_feedforward: false, hand_feedforward: false, apply_torque_limits: false, "
    "grasp: {turn_cup: false}, waist: {limit_deg: 0}, "
    "plan: {path_facing_deg: 0, catch_point: path, path_min_lead_s: 0.35, path_step_s: 0.02, "
    "facing_seeds: 1, facing_enough_deg: 0}}"
)
TODAY = "{plan: {catch_point: path}}"


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)  # (the ended and waited-for ones)
    return usage.ru_utime + usage.ru_stime


def one_round(throws, overrides: str, workers: int) -> tuple[float, float, int, int]:
    """(s of wall time per throw, s of the workers' CPU time per throw, reached, caught) of the
    throws under Camera + overrides."""
    scenario = load_scenario("Camera", overrides=overrides)
    with tempfile.TemporaryDirectory() as out:
        start, cpu = time.perf_counter(), _children_cpu_s()
        executor = default_executor(workers)
        rows = run_batch(throws, scenario, Path(out), executor=executor, progress=False)
        executor.shutdown(wait=True)  # (its workers waited for: their CPU time is counted)
        wall, cpu = time.perf_counter() - start, _children_cpu_s() - cpu
    reached = [r for r in rows if r["verdict"] not in ("unreachable", "invalid_throw")]
    caught = sum(r["verdict"] == "caught" for r in reached)
    return wall / len(rows), cpu / len(rows), len(reached), caught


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
    cpus = {"A": [], "B": []}
    for k in range(args.rounds):
        for name, overrides in (("A", args.a), ("B", args.b)):
            per_throw, cpu, reached, caught = one_round(throws, overrides, args.workers)
            times[name].append(per_throw)
            cpus[name].append(cpu)
            print(
                f"round {k + 1} {name}: {per_throw:.2f} s a throw ({cpu:.2f} s of CPU), "
                f"{caught} / {reached} reached caught ({overrides})",
                flush=True,
            )
    a, b = statistics.mean(times["A"]), statistics.mean(times["B"])
    print(f"time per throw: A {a:.2f} s, B {b:.2f} s, B / A = {b / a:.2f} (goal: at most 1.25)")
    a, b = statistics.mean(cpus["A"]), statistics.mean(cpus["B"])
    print(f"CPU time per throw: A {a:.2f} s, B {b:.2f} s, B / A = {b / a:.2f}")


if __name__ == "__main__":
    main()
