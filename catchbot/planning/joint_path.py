"""The joint-space plan: cubics in the joint angles from the start to the catch configuration, a
hold (with a cushion, if any) and the drop, with knots that keep the shoulder within its human
ranges."""

import math

import numpy as np
from pydrake.trajectories import PiecewisePolynomial
from scipy.optimize import least_squares

from catchbot.kinematics import (
    ARM_JOINT_LIMITS,
    IkStatus,
    JointLimits,
    forward_kinematics,
    shoulder_excess_deg,
)
from catchbot.planning.config import arm_times
from catchbot.planning.cushion import CUSHION_MAX_REACH_FRACTION, Cushion, cushion_motion
from catchbot.planning.plan import CatchPlan
from catchbot.planning.poses import _shoulder_gradient, _shoulder_residual
from catchbot.planning.task_path import JointPath, TaskPlan

#: deg a path may pass a shoulder range by and still count as within it (the samples' spacing).
SHOULDER_TOLERANCE_DEG = 0.5


#: How many points of a plan's path the shoulder check samples.
SHOULDER_SAMPLES = 40


def _path_shoulder_worst(trajectory) -> tuple[float, float]:
    """(deg, s): the most a joint path (a PiecewisePolynomial q(t)) takes the shoulder outside
    its human ranges (kinematics.shoulder_excess_deg) over SHOULDER_SAMPLES points, and when."""
    times = np.linspace(trajectory.start_time(), trajectory.end_time(), SHOULDER_SAMPLES)
    excess = [shoulder_excess_deg(trajectory.value(t).ravel()) for t in times]
    i = int(np.argmax(excess))
    return excess[i], float(times[i])


def path_shoulder_excess_deg(trajectory) -> float:
    """The most (deg) a joint path takes the shoulder outside its human ranges, over
    SHOULDER_SAMPLES points."""
    return _path_shoulder_worst(trajectory)[0]


#: At most this many knots are added to a joint path to bring its shoulder within the ranges.
SHOULDER_VIAS = 4


#: s; no knot is added nearer than this to another (the plan's, the catch's among them).
SHOULDER_VIA_GAP_S = 0.02


def _within_shoulder_ranges(cubic, rebuild, limits: JointLimits) -> tuple:
    """(a joint path whose shoulder stays within its human ranges, its excess in deg as
    path_shoulder_excess_deg measures it). Where the path (cubic, a PiecewisePolynomial q(t))
    goes furthest past them, a knot is added with the path's own rate there and the
    configuration nearest the path's that is SHOULDER_MARGIN_DEG within the ranges (a bounded
    least-squares fit), up to SHOULDER_VIAS times; rebuild(vias) is the path through the plan's
    knots and the vias. The path's knots (the catch among them) are kept: a pose past the ranges
    there stays (the pose's fit is what keeps it within: nearest_facing_configuration's
    shoulder_ranges)."""
    vias = []
    excess, t = _path_shoulder_worst(cubic)
    for _ in range(SHOULDER_VIAS):
        if (
            excess <= SHOULDER_TOLERANCE_DEG
            or min(abs(t - k) for k in cubic.get_segment_times()) < SHOULDER_VIA_GAP_S
        ):
            break  # within, or at one of the plan's knots (or a via already there)
        q_path = cubic.value(t).ravel()
        fit = least_squares(
            lambda q, q_path=q_path: np.concatenate([q - q_path, [_shoulder_residual(q)]]),
            limits.clip(q_path),
            jac=lambda q: np.vstack([np.eye(6), _shoulder_gradient(q)]),
            bounds=(limits.lower, limits.upper),
            max_nfev=50,
        )
        vias.append((t, fit.x, cubic.EvalDerivative(t, 1).ravel()))
        candidate = rebuild(vias)
        worst = _path_shoulder_worst(candidate)
        if worst[0] >= excess:
            vias.pop()
            break  # no better: keep the path as it was
        cubic, (excess, t) = candidate, worst
    return cubic, excess


def _plan_joint_space(
    q_start,
    t0,
    t_catch,
    q_catch,
    shortfall,
    q_drop,
    config,
    dt,
    qdot0,
    v_WCatch=None,
    limits: JointLimits = ARM_JOINT_LIMITS,
) -> CatchPlan:
    """Cubics in the joint angles: from q_start (moving at qdot0) at t0 to q_catch at t_catch,
    a hold of config.hold_s, and to q_drop over config.drop_duration_s, sampled every dt. A
    cubic between two configurations inside the limits, at rest at both ends, stays inside
    them. q_catch None: the catch is out of reach; q_drop None: the drop is.

    With a cushion (config.cushion_speed_fraction > 0 and the ball's velocity v_WCatch given)
    the arm arrives at q_catch moving with the ball and brakes to rest during the hold
    (:func:`cushion_motion`); if the reach to that moving catch would leave the joint ranges,
    or its run-up take more than CUSHION_MAX_REACH_FRACTION of the time left (a late re-plan),
    the plan is the one without a cushion."""
    if not t_catch > t0:
        raise ValueError(f"the catch time {t_catch:.3f} s is not after the start {t0:.3f} s")
    t_hold_end, t_drop = arm_times(t_catch, config)
    if q_catch is None:
        X = forward_kinematics(q_start)
        return CatchPlan(
            TaskPlan(t_catch, X, X, None, t_drop),
            JointPath(
                np.zeros(0),
                np.zeros((0, 6)),
                np.zeros(0, dtype=int),
                IkStatus.MAX_ITERATIONS,
                t_catch,
            ),
            math.inf,
        )
    cushion = (
        cushion_motion(q_catch, v_WCatch, config, limits)
        if v_WCatch is not None
        else Cushion.none(q_catch)
    )
    if cushion.runup > CUSHION_MAX_REACH_FRACTION * (t_catch - t0):
        # The run-up would take the reach's time (measured: a fast throw's reach squeezed into
        # 0.1-0.2 s left the palm 0.1-0.5 m off its path): catch at rest.
        cushion = Cushion.none(q_catch)
    rest = np.zeros(6)

    def cubic_through(cushion, vias=()):
        # (time, q, q') knots: the reach, the run-up, the catch, the braking, the hold, the drop;
        # and the vias that keep the shoulder within its ranges.
        knots = [(t0, q_start, rest if qdot0 is None else np.asarray(qdot0, dtype=float))]
        if cushion.runup > 0.0:
            knots.append((t_catch - cushion.runup, cushion.q_run, rest))
        knots.append((t_catch, q_catch, cushion.qdot_catch))
        if cushion.duration > 0.0:
            knots.append((t_catch + cushion.duration, cushion.q_stop, rest))
        knots.append((t_hold_end, cushion.q_stop, rest))
        if q_drop is not None:
            knots.append((t_drop, np.asarray(q_drop), rest))
        breaks, q_knots, rates = zip(*sorted(knots + list(vias), key=lambda k: k[0]))
        return PiecewisePolynomial.CubicHermite(
            list(breaks), np.column_stack(q_knots), np.column_stack(rates)
        )

    cubic = cubic_through(cushion)
    times = t0 + dt * np.arange(int(round((cubic.end_time() - t0) / dt)) + 1)
    q = cubic.vector_values(times).T
    if cushion.duration > 0.0 and not (
        limits.contains(q.min(axis=0), 1e-9) and limits.contains(q.max(axis=0), 1e-9)
    ):
        # Arriving moving, the moves between the knots leave a range: catch at rest.
        cushion = Cushion.none(q_catch)
        cubic = cubic_through(cushion)
        q = cubic.vector_values(times).T
    shoulder_excess = math.nan
    if config.shoulder_ranges:
        cubic, shoulder_excess = _within_shoulder_ranges(
            cubic, lambda vias: cubic_through(cushion, vias), limits
        )
        q = cubic.vector_values(times).T
    status, failed_at = (
        (IkStatus.CONVERGED, None)
        if q_drop is not None
        else (IkStatus.MAX_ITERATIONS, float(t_hold_end))
    )
    joints = JointPath(times, q, np.zeros(len(times), dtype=int), status, failed_at)
    X_drop = forward_kinematics(q_drop) if q_drop is not None else forward_kinematics(q_catch)
    task = TaskPlan(t_catch, forward_kinematics(q_catch), X_drop, None, t_drop)
    return CatchPlan(
        task, joints, shortfall, joint_cubic=cubic, shoulder_excess_deg=shoulder_excess
    )
