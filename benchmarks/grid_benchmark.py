"""Benchmark the thesis's 30-throw grid: wall time of the whole grid on the local process pool,
the real-time factor per throw, and what bounds it: the same plant stepped alone (PD holding the
home pose, no planning, no logging) for the same simulated time, measured in the same run.
Prints figures; asserts nothing.

    python benchmarks/grid_benchmark.py [--workers N] [--contact point|hydroelastic]
        [--scenario Defaults|Discrete|...]
"""

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from catch_benchmark import plant_alone  # noqa: E402

from catchbot.batch import grid_throws, run_batch  # noqa: E402
from catchbot.experiment import Throw  # noqa: E402
from catchbot.scenario import load_scenario  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=os.cpu_count())
    parser.add_argument("--contact", default="point", choices=["point", "hydroelastic"])
    parser.add_argument("--scenario", default="Defaults", help="a named scenario")
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    scenario.contact.model = args.contact

    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        rows = run_batch(grid_throws(), scenario, Path(out), workers=args.workers, progress=False)
        wall = time.perf_counter() - start
    per_throw = [float(r["wall_time_s"]) for r in rows]
    rtf = [float(r["sim_time_s"]) / float(r["wall_time_s"]) for r in rows]
    caught = sum(r["caught"] == "True" for r in rows)

    # The bare plant for the time a throw simulated (a run ends when its outcome is decided,
    # before duration_for's bound): the centre throw, for the grid's mean simulated time.
    throw = Throw.at_target(0.2, 0.14)
    simulated = [float(r["sim_time_s"]) for r in rows]
    duration = statistics.mean(simulated)
    alone = min(plant_alone(scenario, throw, duration)[0] for _ in range(3))

    print(
        f"grid: 30 throws, {caught} caught, scenario {args.scenario}, contact {args.contact}, "
        f"{args.workers} workers"
    )
    print(f"  wall time of the whole grid      {wall:7.1f} s   (thesis: 22.5 h of CPU)")
    print(
        f"  wall time per throw (in a worker) mean {statistics.mean(per_throw):.2f} s, "
        f"max {max(per_throw):.2f} s; sum {sum(per_throw):.1f} s"
    )
    print(f"  real-time factor per throw       mean {statistics.mean(rtf):.2f}, min {min(rtf):.2f}")
    print(
        f"  parallel efficiency              {sum(per_throw) / (wall * args.workers):.2f} "
        f"(start-up of the worker processes, imports and the last throws' tail)"
    )
    print(
        f"  baseline: the plant stepped alone for a throw's mean simulated time, "
        f"{duration:.2f} s: {alone:.2f} s "
        f"(real-time factor {duration / alone:.2f}); a catch costs "
        f"{statistics.mean(per_throw) / alone:.2f} x that"
    )
    # What the plant alone allows: each throw at the bare plant's cost for its own simulated
    # time, perfectly parallel.
    floor = sum(simulated) * (alone / duration) / args.workers
    print(
        f"  floor: {len(rows)} throws at the plant alone's cost on {args.workers} workers "
        f"{floor:7.1f} s   (issue 10's goal: 15 s; the grid above is {wall / floor:.2f} x "
        f"this)"
    )


if __name__ == "__main__":
    main()
