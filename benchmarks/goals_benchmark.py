"""Issue 10's three speed goals, measured in one run and printed side by side, each with the
floor the plant itself sets on this machine in the same run:

- one catch against the same plant stepped alone (its PD holding the home pose, the same ball
  thrown) for the time the catch simulated; its floor is the same plant replaying the catch's
  own commands (the same reach, impact and carry, with none of the diagram's other systems);
- the 30-throw grid's wall time; its floor is every throw at the bare plant's cost for its
  own simulated time (the centre throw's plant alone, timed at each of its steps), perfectly
  parallel on the workers;
- a map of --map-throws region throws (`catchbot region`'s distribution and seed) under
  --map-scenario; its floor likewise.

Prints figures; asserts nothing (these machines are shared and noisy: read the ratios, which
are measured minutes apart). The map takes most of the time (20 to 40 min for 1,000 throws
on 2 cores); --map-throws 0 leaves it out.

    python benchmarks/goals_benchmark.py [--workers N] [--map-throws 1000]
        [--map-scenario Camera] [--repeat 3] [--out DIR]
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from catch_benchmark import plant_replaying, recorded_commands  # noqa: E402

from catchbot.batch import grid_throws, run_batch  # noqa: E402
from catchbot.experiment import Throw, run_catch  # noqa: E402
from catchbot.region import region_throws  # noqa: E402
from catchbot.scenario import load_scenario  # noqa: E402

GOALS = {"catch": 1.5, "grid": 15.0, "map": 20 * 60.0}  # x the plant alone; s; s (1,000 throws)
CENTRE = Throw.at_target(0.2, 0.14)  # the grid's centre throw


def bare_curve(scenario, duration: float, repeat: int):
    """(t (s), the wall time (s) the scenario's plant alone took to reach t) over `duration`
    simulated seconds of the centre throw, at each of its steps: the fastest of `repeat` runs.
    (Its cost per simulated second is not constant: the ball flies free, then lands.)"""
    from pydrake.systems.framework import EventStatus

    from catchbot.experiment import new_simulator
    from catchbot.scene import build_held_scene

    best = None
    for _ in range(repeat):
        held = build_held_scene(scenario)
        held.set_ball(CENTRE.p_WBall, CENTRE.v_WBall)
        simulator = new_simulator(held.diagram, scenario, held.context)
        t, wall = [], []

        def record(context, t=t, wall=wall):
            t.append(context.get_time())
            wall.append(time.perf_counter())
            return EventStatus.DidNothing()

        simulator.set_monitor(record)
        start = time.perf_counter()
        simulator.Initialize()
        simulator.AdvanceTo(duration)
        curve = (np.array(t), np.array(wall) - start)
        if best is None or curve[1][-1] < best[1][-1]:
            best = curve
    return best


def floor_of(curve, simulated, workers: int) -> float:
    """s: every throw at the plant alone's cost for its own simulated time, in parallel."""
    return float(np.interp(simulated, *curve).sum()) / workers


def one_catch(scenario, repeat: int) -> dict:
    run_catch(scenario, CENTRE)  # (the diagram built, the code warm)
    runs = [run_catch(scenario, CENTRE).result for _ in range(repeat)]
    catch = min(r.wall_time_s for r in runs)
    duration = runs[0].sim_time_s
    alone = float(bare_curve(scenario, duration, repeat)[1][-1])
    times, commands = recorded_commands(scenario, CENTRE)
    replay = min(plant_replaying(scenario, CENTRE, times, commands)[0] for _ in range(repeat))
    return {
        "verdict": runs[0].verdict,
        "sim_s": duration,
        "catch_s": catch,
        "alone_s": alone,
        "replay_s": replay,
    }


def batch(throws, scenario, workers: int, repeat: int, out: Path) -> dict:
    start = time.perf_counter()
    rows = run_batch(throws, scenario, out, workers=workers, progress=False)
    wall = time.perf_counter() - start
    simulated = np.array([float(r["sim_time_s"]) for r in rows if r.get("sim_time_s")])
    curve = bare_curve(scenario, float(simulated.max()), repeat)
    verdicts = {}
    for r in rows:
        verdicts[r["verdict"]] = verdicts.get(r["verdict"], 0) + 1
    return {
        "wall_s": wall,
        "floor_s": floor_of(curve, simulated, workers),
        "throws": len(rows),
        "simulated_s": float(simulated.sum()),
        "verdicts": verdicts,
        "alone_s": float(np.interp(2.4, *curve)),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=os.cpu_count())
    parser.add_argument("--map-throws", type=int, default=1000)
    parser.add_argument("--map-scenario", default="Camera")
    parser.add_argument(
        "--repeat", type=int, default=3, help="runs of each single run; the best counts"
    )
    parser.add_argument(
        "--out", help="keep the grid's and the map's results here (default: a temporary folder)"
    )
    args = parser.parse_args()
    grid_scenario, map_scenario = load_scenario(), load_scenario(args.map_scenario)
    started = time.perf_counter()

    catch = one_catch(grid_scenario, args.repeat)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out or tmp)
        grid = batch(grid_throws(), grid_scenario, args.workers, args.repeat, out / "grid")
        region = None
        if args.map_throws > 0:
            throws = region_throws(args.map_throws, map_scenario.random_seed)
            region = batch(throws, map_scenario, args.workers, args.repeat, out / "region")

    print(f"issue 10's goals, {args.workers} workers, {time.perf_counter() - started:.0f} s in all")
    print(
        f"  one catch (Defaults, the grid's centre, {catch['verdict']}, {catch['sim_s']:.2f} s "
        f"simulated): {catch['catch_s']:.2f} s; the plant alone {catch['alone_s']:.2f} s; the "
        f"plant replaying the catch's commands {catch['replay_s']:.2f} s"
    )
    print(
        f"  the grid (Defaults): {grid['verdicts']}, {grid['simulated_s']:.1f} s simulated, "
        f"the plant alone {grid['alone_s']:.2f} s for 2.4 s"
    )
    if region is not None:
        print(
            f"  the map ({args.map_scenario}, {region['throws']} throws, seed "
            f"{map_scenario.random_seed}): {region['verdicts']}, {region['simulated_s']:.0f} "
            f"s simulated, the plant alone {region['alone_s']:.2f} s for 2.4 s"
        )
    print()
    print(
        f"  {'goal':32s} {'target':>9s} {'measured':>9s} {'floor':>9s}  floor: what the plant "
        f"itself costs"
    )
    ratio = catch["catch_s"] / catch["alone_s"]
    floor = catch["replay_s"] / catch["alone_s"]
    print(
        f"  {'one catch / the plant alone':32s} {GOALS['catch']:8.2f}x {ratio:8.2f}x "
        f"{floor:8.2f}x  the plant replaying the catch / the plant alone"
    )
    print(
        f"  {'the 30-throw grid':32s} {GOALS['grid']:8.1f}s {grid['wall_s']:8.1f}s "
        f"{grid['floor_s']:8.1f}s  every throw at the plant alone's cost, perfectly parallel"
    )
    if region is not None:
        goal = GOALS["map"] * region["throws"] / 1000  # (20 min for 1,000, pro rata)
        name = f"a {region['throws']}-throw map"
        print(
            f"  {name:32s} {goal:8.0f}s {region['wall_s']:8.0f}s {region['floor_s']:8.0f}s  "
            f"the same, for its throws"
        )


if __name__ == "__main__":
    main()
