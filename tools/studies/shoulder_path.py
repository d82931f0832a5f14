"""Where along its planned path the shoulder leaves its human ranges: for each grid throw whose
plan goes past them (kinematics.shoulder_excess_deg), the excess at the catch pose and the
largest along the path, when, and the shoulder's clinical angles there (the scenario's
planner, exact sensing). With --simulate, each of those throws is caught too, and the
measured motion's largest excess is printed with its time from the catch.

    python tools/studies/shoulder_path.py [--scenario Defaults] [--set YAML] [--simulate]
"""

import argparse

import numpy as np

from catchbot.ballistics import plane_crossing, thesis_throw
from catchbot.batch import GRID_H, GRID_X
from catchbot.clearance import shared_arm_clearance
from catchbot.experiment import Throw, run_catch
from catchbot.kinematics import Q_HOME, shoulder_angles, shoulder_excess_deg
from catchbot.planning import plan_catch
from catchbot.prediction import PredictedCatch
from catchbot.scenario import load_scenario


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="Defaults")
    parser.add_argument(
        "--set",
        default=None,
        metavar="YAML",
        help="YAML applied on top, e.g. '{plan: {shoulder_ranges: false}}'",
    )
    parser.add_argument(
        "--simulate",
        action="store_true",
        help="simulate each throw listed and print its measured excess",
    )
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario, overrides=args.set)
    clearance = (
        shared_arm_clearance().path_clearance if scenario.plan.roll_choice == "best" else None
    )
    simulated = (" measured in the simulation |", " --- |") if args.simulate else ("", "")
    print(
        "| target (x, h) m | excess at the catch pose (deg) | largest on the path (deg) | at "
        "(s before the catch) | elevation / plane / rotation there (deg) |" + simulated[0]
    )
    print("| --- | --- | --- | --- | --- |" + simulated[1])
    for x in GRID_X:
        for h in GRID_H:
            c = plane_crossing(*thesis_throw(x, h))
            plan = plan_catch(
                Q_HOME,
                0.0,
                PredictedCatch.from_crossing(c),
                scenario.plan,
                scenario.ik,
                limits=scenario.arm_joint_limits(),
                clearance=clearance,
            )
            if not plan.reaches_catch:
                continue
            q = plan.trajectory()
            times = np.linspace(q.start_time(), q.end_time(), 400)
            excess = [shoulder_excess_deg(q.value(t).ravel()) for t in times]
            i = int(np.argmax(excess))
            if excess[i] <= 0.0:
                continue
            a = shoulder_angles(q.value(times[i]).ravel())
            line = (
                f"| ({x:g}, {h:g}) | {shoulder_excess_deg(q.value(c.time).ravel()):.2f} | "
                f"{excess[i]:.2f} | {c.time - times[i]:.3f} | {a['elevation']:.0f} / "
                f"{a['plane']:.0f} / {a['rotation']:.0f} |"
            )
            if args.simulate:
                run = run_catch(scenario, Throw.at_target(x, h))
                measured = [shoulder_excess_deg(qk) for qk in run.q]
                k = int(np.argmax(measured))
                line += (
                    f" {run.result.verdict}, {measured[k]:.2f} deg at "
                    f"{run.t[k] - run.result.catch_time_s:+.3f} s from the catch |"
                )
            print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
