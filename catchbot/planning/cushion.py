"""A cushioning catch: the palm meets the ball moving with it, then brakes to rest over a stroke
(PlanConfig.cushion_*), as a human catcher's hand gives."""

import dataclasses

import numpy as np

from catchbot.kinematics import (
    ARM_JOINT_LIMITS,
    R_W_T,
    JointLimits,
    geometric_jacobian,
)
from catchbot.planning.config import PlanConfig

#: Weights of the least-squares solve for the joint rates of the palm's cushion velocity: the
#: palm's turning (rad/s) counts as CUSHION_TURN_WEIGHT m/s of its speed's error (it may turn a
#: little rather than whip the wrist), and the damping (per rad/s) keeps the rates bounded
#: near a singular pose.
CUSHION_TURN_WEIGHT = 0.3  # m/rad


CUSHION_DAMPING = 0.05  # m/rad


#: The cushion stops within this fraction of the hold (the hand holds still before the drop).
CUSHION_MAX_HOLD_FRACTION = 0.8


#: The run-up may take at most this fraction of the time from the plan's start to the catch.
CUSHION_MAX_REACH_FRACTION = 0.25


MIN_CUSHION_PHASE_S = 0.01  # s: a shorter run-up is none (the reach ends moving)


@dataclasses.dataclass(frozen=True)
class Cushion:
    """How the palm moves with the ball about the catch: from rest at q_run (rad) it speeds up
    over ``runup`` seconds to joint rates qdot_catch (rad/s) at the catch, then brakes over
    ``duration`` seconds to rest at q_stop. No cushion: zero rates and durations."""

    q_run: np.ndarray
    qdot_catch: np.ndarray
    q_stop: np.ndarray
    runup: float
    duration: float

    @staticmethod
    def none(q_catch) -> "Cushion":
        q = np.asarray(q_catch, dtype=float)
        return Cushion(q, np.zeros(6), q, 0.0, 0.0)


def _room(q, step, limits: JointLimits) -> float:
    """The largest fraction (<= 1) of the straight move q -> q + step inside the limits."""
    room = 1.0
    lower, upper = np.asarray(limits.lower), np.asarray(limits.upper)
    for i in range(6):
        if step[i] > 0.0:
            room = min(room, max(0.0, (upper[i] - q[i]) / step[i]))
        elif step[i] < 0.0:
            room = min(room, max(0.0, (lower[i] - q[i]) / step[i]))
    return room


def cushion_motion(
    q_catch: np.ndarray, v_WCatch, config: PlanConfig, limits: JointLimits = ARM_JOINT_LIMITS
) -> Cushion:
    """The cushion of config at the catch configuration q_catch for a ball arriving at
    v_WCatch (m/s, W).

    The palm meets the ball moving along it at cushion_speed_fraction of its speed (joint
    rates by a weighted, damped least-squares solve of the Jacobian: the palm's speed matched,
    its turning kept small). It gets there from rest by a constant acceleration over
    cushion_runup_m along the ball's path, and brakes from it at a constant rate to rest over
    cushion_stroke_m, which takes 2 stroke / (the palm's speed). In joint space a constant rate of
    change of q' is exactly the cubic Hermite between (q, 0) and (q + qdot T / 2, qdot), so
    the planner's cubics carry it. The run-up and the stroke are shortened where they would
    leave the joint ranges (the stroke also to most of the hold); no cushion when the fraction
    is 0 or the ranges leave less than a tenth of the stroke."""
    q_catch = np.asarray(q_catch, dtype=float)
    fraction = config.cushion_speed_fraction
    v_T = R_W_T.T @ np.asarray(v_WCatch, dtype=float)
    speed = float(np.linalg.norm(v_T))
    if fraction <= 0.0 or speed <= 0.0:
        return Cushion.none(q_catch)
    J = geometric_jacobian(q_catch)
    A = np.vstack([J[3:], CUSHION_TURN_WEIGHT * J[:3], CUSHION_DAMPING * np.eye(6)])
    b = np.concatenate([fraction * v_T, np.zeros(9)])
    qdot = np.linalg.lstsq(A, b, rcond=None)[0]
    palm_speed = float(np.linalg.norm(J[3:] @ qdot))
    if palm_speed <= 0.0:
        return Cushion.none(q_catch)
    duration = min(
        2.0 * config.cushion_stroke_m / palm_speed, CUSHION_MAX_HOLD_FRACTION * config.hold_s
    )
    runup = 2.0 * config.cushion_runup_m / palm_speed
    stroke_room = _room(q_catch, qdot * duration / 2.0, limits)
    if stroke_room < 0.1:
        return Cushion.none(q_catch)
    duration *= stroke_room
    runup *= _room(q_catch, -qdot * runup / 2.0, limits)
    if runup < MIN_CUSHION_PHASE_S:
        runup = 0.0  # no room behind the catch: the palm meets the ball from the reach
    return Cushion(
        q_catch - qdot * runup / 2.0, qdot, q_catch + qdot * duration / 2.0, runup, duration
    )
