"""What a run's logs say of its throw: where the ball left the hand and how fast, its spin,
where it came down through the target's height, and the torques of each throw phase. Pure
numpy on the logged series (catchbot.measurement calls it)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from catchbot.kinematics import R_W_T, forward_kinematics
from catchbot.throwing.plan import ThrowPlan

#: The throw's phases, for the torques: (name, start, end) attributes of ThrowPhases.
THROW_TORQUE_PHASES = (
    ("windup", "windup", "swing"),
    ("swing", "swing", "release"),
    ("follow_through", "release", "end"),
)


@dataclasses.dataclass
class ThrowOutcome:
    """A throw's measurements (SI units; None where the run did not show it)."""

    verdict: str  # "thrown" (down through the target's height within the tolerance) or
    # "throw_missed"
    throw_error_m: float | None  # from the target to where the ball came down through its height
    throw_landing_m: list[float] | None
    throw_target_m: list[float]
    throw_release_time_s: float | None  # the ball's last touch of the hand after the swing began
    throw_release_speed_m_s: float | None
    throw_planned_speed_m_s: float | None
    throw_direction_error_deg: float | None  # the measured release velocity against the plan's
    throw_spin_rad_s: float | None  # |w| of the ball just after the release
    # The ball's velocity just after the release less the palm's planned one, in the palm's
    # frame at the release configuration, per m/s of the palm's speed: what
    # ThrowConfig.release_residual models (the same to the measurement when it is right).
    throw_release_residual: list[float] | None
    # max over the joints of peak |torque| / limit in each throw phase
    throw_torque_ratio_windup: float | None
    throw_torque_ratio_swing: float | None
    throw_torque_ratio_follow_through: float | None
    throw_note: str | None = None


def crossing_down(t, p, z: float, after: float):
    """(time, point) where the sampled path p (N, 3) at times t first comes down through the
    height z after `after` (s), linear between the samples; None if it does not."""
    idx = np.flatnonzero((t[1:] > after) & (p[:-1, 2] >= z) & (p[1:, 2] < z))
    if not len(idx):
        return None
    i = int(idx[0])
    s = (p[i, 2] - z) / (p[i, 2] - p[i + 1, 2])
    return float(t[i] + s * (t[i + 1] - t[i])), p[i] + s * (p[i + 1] - p[i])


def throw_outcome(
    plan: ThrowPlan | None,
    target,
    tolerance_m: float,
    t,
    p_ball,
    v_ball,
    w_ball,
    hand_touch,
    t_step,
    step_torque,
    torque_limits,
) -> ThrowOutcome:
    """The throw's measurements from the logs: times t (s), the ball's position, velocity and
    angular velocity (N, 3) in W, whether the hand touched it at each sample (N,), and the
    arm's torques (M, 6) at the times t_step with their limits (N m)."""
    target = np.asarray(target, dtype=float)
    none = dict.fromkeys(
        (
            "throw_error_m",
            "throw_landing_m",
            "throw_release_time_s",
            "throw_release_speed_m_s",
            "throw_planned_speed_m_s",
            "throw_direction_error_deg",
            "throw_spin_rad_s",
            "throw_release_residual",
            "throw_torque_ratio_windup",
            "throw_torque_ratio_swing",
            "throw_torque_ratio_follow_through",
        )
    )
    if plan is None or not plan.ok:
        note = plan.error if plan is not None else "the arm never held the ball for a throw"
        return ThrowOutcome("throw_missed", throw_target_m=target.tolist(), throw_note=note, **none)
    phases, limits = plan.phases, np.asarray(torque_limits, dtype=float)
    out = dict(none)
    for name, start, end in THROW_TORQUE_PHASES:
        sel = (t_step >= getattr(phases, start)) & (t_step < getattr(phases, end))
        if sel.any():
            out[f"throw_torque_ratio_{name}"] = float((np.abs(step_torque[sel]) / limits).max())
    out["throw_planned_speed_m_s"] = plan.release.speed
    touched = np.flatnonzero(np.asarray(hand_touch, dtype=bool) & (t >= phases.swing))
    note = None
    if not len(touched) or touched[-1] + 1 >= len(t):
        note = "the ball did not leave the hand"
    else:
        i = int(touched[-1]) + 1  # the first sample in free flight
        v, planned = v_ball[i], plan.release.v_WRelease
        out["throw_release_time_s"] = float(t[i])
        out["throw_release_speed_m_s"] = float(np.linalg.norm(v))
        cos = float(v @ planned) / (np.linalg.norm(v) * np.linalg.norm(planned))
        out["throw_direction_error_deg"] = math.degrees(math.acos(min(1.0, max(-1.0, cos))))
        out["throw_spin_rad_s"] = float(np.linalg.norm(w_ball[i]))
        v_palm = plan.swing.v_WRelease
        R_WP = R_W_T @ forward_kinematics(plan.swing.q_release)[:3, :3]
        out["throw_release_residual"] = (R_WP.T @ (v - v_palm) / np.linalg.norm(v_palm)).tolist()
        down = crossing_down(t, p_ball, float(target[2]), float(t[i]))
        if down is None:
            note = "the ball did not come down through the target's height"
        else:
            out["throw_landing_m"] = down[1].tolist()
            out["throw_error_m"] = float(np.linalg.norm(down[1] - target))
    error = out["throw_error_m"]
    verdict = "thrown" if error is not None and error <= tolerance_m else "throw_missed"
    return ThrowOutcome(verdict, throw_target_m=target.tolist(), throw_note=note, **out)


__all__ = ["THROW_TORQUE_PHASES", "ThrowOutcome", "crossing_down", "throw_outcome"]
