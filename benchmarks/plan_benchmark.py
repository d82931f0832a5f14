"""Benchmark the catch planner alone on the thesis's 30 grid throws: the defaults' joint-space
plan (the search over the palm's rolls, their IK within the human ranges and their clearance
from the ball's path) against the thesis's task-space plan (an IK solve per 1 ms control step),
measured in the same run, in one process, and the cost of a call of the shoulder's clinical
angles, which its fits evaluate thousands of times a throw. Prints figures; asserts nothing.

    python benchmarks/plan_benchmark.py
"""

import statistics
import time
import timeit

import numpy as np

from catchbot.ballistics import plane_crossing
from catchbot.batch import grid_throws
from catchbot.clearance import ArmClearance
from catchbot.kinematics import Q_HOME, WIDE_JOINT_LIMITS, shoulder_angles, shoulder_angles_of
from catchbot.planning import PlanConfig, plan_catch, thesis_plan
from catchbot.scenario import load_scenario


def main():
    scenario = load_scenario()
    clearance = ArmClearance()
    crossings = [plane_crossing(t.throw.p_WBall, t.throw.v_WBall) for t in grid_throws()]
    c = crossings[0]
    plan_catch(Q_HOME, 0.0, c.time, c.p_WBall, c.v_WBall, PlanConfig(),
               limits=scenario.arm_joint_limits(), clearance=clearance.path_clearance)  # imports
    for name, config, limits, check in (
            ("joint space, roll search (defaults)", PlanConfig(), scenario.arm_joint_limits(),
             clearance.path_clearance),
            ("task space, IK every 1 ms (Thesis)", thesis_plan(), WIDE_JOINT_LIMITS, None)):
        times, exact = [], []
        for c in crossings:
            start = time.perf_counter()
            plan = plan_catch(Q_HOME, 0.0, c.time, c.p_WBall, c.v_WBall, config,
                              dt=scenario.control_period_s, limits=limits, clearance=check)
            times.append(time.perf_counter() - start)
            exact.append(plan.orientation_shortfall < 1e-3)
        facing = [t for t, e in zip(times, exact) if e]
        turned = [t for t, e in zip(times, exact) if not e]
        print(f"{name}: mean {statistics.mean(times):.3f} s, max {max(times):.3f} s per throw"
              + (f"; facing the ball {statistics.mean(facing):.3f} s ({len(facing)})"
                 if facing else "")
              + (f", turned {statistics.mean(turned):.3f} s ({len(turned)})" if turned else ""))

    # The shoulder's clinical angles, which the defaults' fits evaluate thousands of times a
    # throw (kinematics.shoulder_angles: the joint frames to the elbow, then shoulder_angles_of).
    q, n = np.asarray(Q_HOME), 20000
    whole = min(timeit.repeat(lambda: shoulder_angles(q), number=n, repeat=3)) / n
    upper, fore = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    angles = min(timeit.repeat(lambda: shoulder_angles_of(upper, fore), number=n, repeat=3)) / n
    print(f"kinematics.shoulder_angles: {1e6 * whole:.1f} us a call, of which "
          f"shoulder_angles_of {1e6 * angles:.1f} us")


if __name__ == "__main__":
    main()
