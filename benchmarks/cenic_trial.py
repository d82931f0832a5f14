"""Drake 1.51.1's error-controlled `cenic` integrator on a continuous plant, which resolves the
ball's 3 ms bounce that the discrete 1 ms step cannot (issue 7). Prints:

1. the ball's bounce (catchbot.bounce's set-up: thrown at 5 m/s along the normal, no gravity)
   under cenic at several accuracies, against the contact law solved without a time step;
2. the arm's PD holding its home pose for 2 s (the held scene: no planning, no ball in the
   hand), under cenic and, as the control, on the discrete plant at 1 ms: how far each joint
   strays from home;
3. with --catch, the grid's centre catch with the default scenario at the first accuracy: the
   verdict, the simulated and wall time, and when the palm first left its planned path by more
   than 5 cm (never, now; it did at 1.0 s before the diagram avoided Drake's two faults:
   Scenario._validate_continuous, build_catch_diagram).

    python benchmarks/cenic_trial.py [--accuracies 1e-4 1e-5 1e-6] [--catch]
"""

import argparse
import time

import numpy as np

from catchbot.bounce import reference_bounce, simulate_bounce
from catchbot.experiment import new_simulator
from catchbot.kinematics import JOINT_NAMES, Q_HOME
from catchbot.scenario import load_scenario
from catchbot.scene import build_held_scene

SAMPLE_S = 1e-3  # s, how often the held arm is advanced to (the catch's control period)


def cenic_bounce(surface: str, model: str, speed: float, accuracy: float):
    """(restitution, wall s) of the ball's bounce under cenic (catchbot bounce's CENIC
    column: steps bounded by 1 ms events, as in a catch)."""
    start = time.perf_counter()
    bounce = simulate_bounce(surface, model, speed, 0.0, accuracy=accuracy)
    return bounce.restitution, time.perf_counter() - start


def held_arm(accuracy: float | None):
    """[(t, steps, largest joint deviation from home, rad)] every 0.1 s for 2 s of the arm's
    PD holding home: under cenic at accuracy, or (None) on the discrete 1 ms plant."""
    scenario = load_scenario(
        "Defaults" if accuracy is not None else "Discrete", overrides="{contact: {model: point}}"
    )
    if accuracy is not None:
        scenario.simulator_config.accuracy = accuracy
    held = build_held_scene(scenario)
    simulator = new_simulator(held.diagram, scenario, held.context)
    plant, arm = held.scene.plant, held.scene.arm
    simulator.Initialize()
    out = []
    per_record = int(round(0.1 / SAMPLE_S))
    for k in range(1, 20 * per_record + 1):
        # Each AdvanceTo within one step of the last: the step ends on it, no sliver after.
        simulator.AdvanceTo(k * SAMPLE_S)
        if k % per_record:
            continue
        q = np.array(
            [plant.GetJointByName(n, arm).get_angle(held.plant_context) for n in JOINT_NAMES]
        )
        out.append((k * SAMPLE_S, simulator.get_num_steps_taken(), float(np.abs(q - Q_HOME).max())))
    return out


def cenic_catch(accuracy: float):
    """(verdict, simulated s, wall s, when the palm was first 5 cm off its path or None) of the
    grid's centre catch with the default scenario at `accuracy`."""
    from catchbot.experiment import Throw, run_catch

    scenario = load_scenario()
    scenario.simulator_config.accuracy = accuracy
    run = run_catch(scenario, Throw.at_target(0.2, 0.14))
    off = np.flatnonzero(run.position_error > 0.05)
    return (
        run.result.verdict,
        run.result.sim_time_s,
        run.result.wall_time_s,
        float(run.t[off[0]]) if len(off) else None,
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--accuracies", nargs="+", type=float, default=[1e-4, 1e-5, 1e-6])
    parser.add_argument("--catch", action="store_true", help="also the whole catch (~15 s)")
    args = parser.parse_args()
    print("1. the bounce at 5 m/s: restitution under cenic (wall ms) | without a step")
    for surface, model in (("rigid", "point"), ("rigid", "hydroelastic"), ("padding", "point")):
        law = reference_bounce(surface, model, 5.0)
        cells = []
        for accuracy in args.accuracies:
            e, wall = cenic_bounce(surface, model, 5.0, accuracy)
            cells.append(f"{accuracy:g}: {e:.3f} ({1e3 * wall:.0f})")
        print(f"  {surface:8s} {model:12s} " + "  ".join(cells) + f"  | {law.restitution:.3f}")
    print("2. the arm's PD holding home for 2 s: the largest joint's deviation (rad) at t")
    for label, accuracy in (
        ("discrete 1 ms", None),
        (f"cenic {args.accuracies[0]:g}", args.accuracies[0]),
    ):
        rows = held_arm(accuracy)
        worst = max(rows, key=lambda row: row[2])
        print(
            f"  {label:14s} "
            + " ".join(f"{t:.1f}:{d:.3f}" for t, _, d in rows[::2])
            + f"  (largest {worst[2]:.3f} rad at {worst[0]:.1f} s; {rows[-1][1]} steps)"
        )
    if args.catch:
        verdict, simulated, wall, off = cenic_catch(args.accuracies[0])
        print(
            f"3. the centre catch under cenic {args.accuracies[0]:g}: {verdict}, "
            f"{simulated:.2f} s simulated in {wall:.1f} s of wall time; the palm 5 cm off its "
            "path from " + (f"{off:.3f} s" if off is not None else "never")
        )


if __name__ == "__main__":
    main()
