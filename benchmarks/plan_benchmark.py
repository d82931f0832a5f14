"""Benchmark the catch planner alone on the thesis's 30 grid throws: the defaults' joint-space
plan (the search over the palm's rolls, their IK within the human ranges and their clearance
from the ball's path) against the thesis's task-space plan (an IK solve per 1 ms control step),
measured in the same run, in one process, and the cost of a call of the shoulder's clinical
angles, which its fits evaluate thousands of times a throw. Then the first plan of each of the
first --region-throws throws of the region map's distribution (`catchbot region`'s, the Camera
scenario's air) whose plane crossing is within MAX_REACH_M, from the home pose: with the quick
position check (PlanConfig.position_check, the default) and without it, interleaved, and
whether the two agree. Prints figures; asserts nothing.

A joint-space re-plan with the motors' torque check and without it, too.

    python benchmarks/plan_benchmark.py [--region-throws 60]
"""

import argparse
import dataclasses
import statistics
import time
import timeit

import numpy as np

from catchbot.ballistics import CATCH_PLANE_Y, plane_crossing
from catchbot.batch import grid_throws
from catchbot.clearance import ArmClearance
from catchbot.contact import BALL_MASS, BALL_RADIUS
from catchbot.estimation import BallEstimate, FlightModel, predicted_crossing
from catchbot.kinematics import (
    MAX_REACH_M,
    Q_HOME,
    WIDE_JOINT_LIMITS,
    shoulder_angles,
    shoulder_angles_of,
)
from catchbot.planning import PlanConfig, plan_catch, replan_joint_space, thesis_plan
from catchbot.prediction import PredictedCatch
from catchbot.region import region_throws
from catchbot.scenario import load_scenario


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--region-throws",
        type=int,
        default=60,
        help="how many of the region map's throws to plan for (default 60)",
    )
    args = parser.parse_args()
    scenario = load_scenario()
    clearance = ArmClearance()
    crossings = [plane_crossing(t.throw.p_WBall, t.throw.v_WBall) for t in grid_throws()]
    c = crossings[0]
    plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        PlanConfig(),
        limits=scenario.arm_joint_limits(),
        clearance=clearance.path_clearance,
    )  # imports
    for name, config, limits, check in (
        (
            "joint space, roll search (defaults)",
            PlanConfig(),
            scenario.arm_joint_limits(),
            clearance.path_clearance,
        ),
        ("task space, IK every 1 ms (Thesis)", thesis_plan(), WIDE_JOINT_LIMITS, None),
    ):
        times, exact = [], []
        for c in crossings:
            start = time.perf_counter()
            plan = plan_catch(
                Q_HOME,
                0.0,
                PredictedCatch.from_crossing(c),
                config,
                dt=scenario.control_period_s,
                limits=limits,
                clearance=check,
            )
            times.append(time.perf_counter() - start)
            exact.append(plan.orientation_shortfall < 1e-3)
        facing = [t for t, e in zip(times, exact) if e]
        turned = [t for t, e in zip(times, exact) if not e]
        print(
            f"{name}: mean {statistics.mean(times):.3f} s, max {max(times):.3f} s per throw"
            + (
                f"; facing the ball {statistics.mean(facing):.3f} s ({len(facing)})"
                if facing
                else ""
            )
            + (f", turned {statistics.mean(turned):.3f} s ({len(turned)})" if turned else "")
        )

    # The shoulder's clinical angles, which the defaults' fits evaluate thousands of times a
    # throw (kinematics.shoulder_angles: the joint frames to the elbow, then shoulder_angles_of).
    q, n = np.asarray(Q_HOME), 20000
    whole = min(timeit.repeat(lambda: shoulder_angles(q), number=n, repeat=3)) / n
    upper, fore = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    angles = min(timeit.repeat(lambda: shoulder_angles_of(upper, fore), number=n, repeat=3)) / n
    print(
        f"kinematics.shoulder_angles: {1e6 * whole:.1f} us a call, of which "
        f"shoulder_angles_of {1e6 * angles:.1f} us"
    )
    replans(crossings, scenario)
    region_plans(args.region_throws, clearance)


def replans(crossings, scenario) -> None:
    """A camera's re-plan (replan_joint_space, 0.1 s before the catch, to a catch moved 1 cm)
    on each grid throw's default plan, with the motors' torque check (the defaults: a re-plan
    over a limit is refused) and without it, interleaved."""
    from catchbot.measurement import torque_limits

    limits, times = torque_limits(), {True: [], False: []}
    for c in crossings:
        catch = PredictedCatch.from_crossing(c)
        plan = plan_catch(Q_HOME, 0.0, catch, PlanConfig(), limits=scenario.arm_joint_limits())
        t = c.time - 0.1
        q_now = plan.trajectory().value(t).ravel()
        moved = PredictedCatch(c.time, c.p_WBall + np.array([0.01, 0.0, 0.0]), c.v_WBall)
        for checked in (True, False):
            start = time.perf_counter()
            replan_joint_space(
                plan,
                q_now,
                t,
                moved,
                PlanConfig(),
                limits=scenario.arm_joint_limits(),
                torque_limits=limits if checked else None,
            )
            times[checked].append(time.perf_counter() - start)
    with_check, without = (1e3 * statistics.mean(times[k]) for k in (True, False))
    print(
        f"a joint-space re-plan: {with_check:.1f} ms with the torque check, {without:.1f} ms "
        f"without (the check {with_check - without:.1f} ms a re-plan; ratio "
        f"{with_check / without:.2f})"
    )


def region_plans(n: int, clearance) -> None:
    """The first plans of the region map's first n throws, with and without the quick check."""
    camera = load_scenario("Camera")
    model = FlightModel(k=camera.drag.k(BALL_MASS, BALL_RADIUS))
    configs = {
        "check": camera.plan,
        "search": dataclasses.replace(camera.plan, position_check=False),
    }
    times = {name: {True: [], False: []} for name in configs}
    agree = 0
    for item in region_throws(n, camera.random_seed):
        throw = item.throw
        state = np.concatenate([throw.p_WBall, throw.v_WBall]).astype(float)
        try:
            t, p, v = predicted_crossing(
                BallEstimate(0.0, state, np.zeros((6, 6))), model, CATCH_PLANE_Y
            )
        except ValueError:
            continue
        if np.linalg.norm(p) > MAX_REACH_M or t < 0.2:
            continue  # out of reach without a plan, or too soon for one
        reached = {}
        for name, config in configs.items():
            start = time.perf_counter()
            plan = plan_catch(
                Q_HOME,
                0.1,
                PredictedCatch(t, p, v),
                config,
                dt=camera.control_period_s,
                limits=camera.arm_joint_limits(),
                clearance=clearance.path_clearance,
            )
            reached[name] = plan.reaches_catch
            times[name][plan.reaches_catch].append(time.perf_counter() - start)
        agree += reached["check"] == reached["search"]
    points = len(times["check"][True]) + len(times["check"][False])
    for name, label in (
        ("check", "with the quick position check (the default)"),
        ("search", "the whole search at every point"),
    ):
        parts = [
            f"{'reached' if r else 'out of reach'} {statistics.mean(ts):.3f} s ({len(ts)})"
            for r, ts in times[name].items()
            if ts
        ]
        total = sum(sum(ts) for ts in times[name].values())
        print(
            f"region throws' first plans, {label}: {total:.1f} s for {points} points; "
            + ", ".join(parts)
        )
    print(f"the two agree on reached or out of reach at {agree} of {points} points")


if __name__ == "__main__":
    main()
