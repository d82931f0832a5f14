"""Inverse kinematics: two methods behind one interface (:func:`solve_ik`).

- ``"thesis"``: the thesis's own method, reproduced on purpose (section 5.1.2, Appendix A):
  Newton-Raphson on the residual (ZXZ Euler angles, palm position) with a forward-difference
  Jacobian of step 0.12 rad. Its only changes make it well defined: angle residuals are wrapped
  to (-pi, pi], the stopping test uses the largest *absolute* residual (Appendix A's ``tcheck``
  takes the largest signed one), and it stops with a status after ``max_iterations`` or when
  the joints run away instead of looping forever.
- ``"robust"``: damped least squares on the exact geometric Jacobian with the pose error in
  SE(3) (position error and the rotation vector of R_desired R^T), a bounded step, joint limits
  respected by projection, and a clear status when the target cannot be reached.
"""

import dataclasses
import enum
import math

import numpy as np
from pydrake.math import RotationMatrix

from catchbot.kinematics.fk import (
    _jacobian_from_frames,
    _joint_frames,
    forward_kinematics,
    pose_to_task,
    thesis_residual,
)
from catchbot.kinematics.ranges import ARM_JOINT_LIMITS, JointLimits

# ---------------------------------------------------------------------------------------------
# Inverse kinematics.


class IkStatus(enum.Enum):
    CONVERGED = "converged"
    MAX_ITERATIONS = "max_iterations"  # no convergence within the iteration budget
    DIVERGED = "diverged"  # the thesis's method ran away (joint step or angle too large)
    JOINT_LIMITS = "joint_limits"  # the nearest pose within the limits is not the target
    UNREACHABLE = "unreachable"  # the target is outside the workspace (stalled far from it)


@dataclasses.dataclass
class IkConfig:
    """Settings of :func:`solve_ik`."""

    method: str = "robust"  # "robust" (damped least squares, exact Jacobian) or "thesis"
    tolerance: float = 2.5e-4  # thesis: on every residual component, m and rad alike
    max_iterations: int = 50
    fd_step: float = 0.12  # rad; the thesis's forward-difference step ("thesis" only)
    damping: float = 1e-3  # damped-least-squares lambda ("robust"; m or rad)
    max_step: float = 0.3  # rad; largest joint change per iteration ("robust")
    respect_joint_limits: bool = True
    # "robust": iterations always taken, even when the seed is already within the tolerance.
    # One step more makes the solution nearly exact (quadratic convergence), so that q along a
    # path is smooth; stopping at the tolerance, as the thesis does, turns a slow stretch of the
    # path into a staircase of q_d whose steps show as torque noise (cf. section 6.3).
    min_iterations: int = 1

    def validate(self) -> None:
        if self.method not in IK_METHODS:
            raise ValueError(f"ik method {self.method!r} is not one of {sorted(IK_METHODS)}")
        for name, high in (("tolerance", 0.1), ("fd_step", 0.5), ("max_step", math.pi)):
            value = getattr(self, name)
            if not (math.isfinite(value) and 1e-12 <= value <= high):
                raise ValueError(f"ik {name} must be in [1e-12, {high:g}], got {value!r}")
        # Bounded: the IK runs at every control step, so a huge count is hours of solving.
        if not 1 <= self.max_iterations <= 1000:
            raise ValueError(f"ik max_iterations must be in [1, 1000], got {self.max_iterations}")
        if not 0 <= self.min_iterations <= self.max_iterations:
            raise ValueError(
                f"ik min_iterations must be in [0, max_iterations], got {self.min_iterations}"
            )
        # >= 1e-6: with none (or one whose square underflows), J J^T is singular wherever the
        # arm is singular (tests/test_hostile_inputs.py found it).
        if not (math.isfinite(self.damping) and 1e-6 <= self.damping <= 1.0):
            raise ValueError(f"ik damping must be in [1e-6, 1], got {self.damping!r}")


@dataclasses.dataclass
class IkResult:
    q: np.ndarray  # the solution, or the last iterate when not converged
    status: IkStatus
    iterations: int
    position_error: float  # m, |p(q) - p_desired|
    rotation_error: float  # rad, geodesic angle between R(q) and R_desired

    @property
    def success(self) -> bool:
        """True when the palm frame is at the target within the tolerance."""
        return self.status is IkStatus.CONVERGED


def pose_error(X: np.ndarray, X_desired: np.ndarray) -> tuple[float, float]:
    """(position error m, geodesic rotation angle rad) between two poses."""
    dp = float(np.linalg.norm(X[:3, 3] - X_desired[:3, 3]))
    return dp, rotation_angle(X_desired[:3, :3] @ X[:3, :3].T)


def rotation_angle(R: np.ndarray) -> float:
    """The angle (rad) of a rotation matrix (Drake's angle-axis: accurate near 0 and pi)."""
    return RotationMatrix(R).ToAngleAxis().angle()


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    """log(R) as a rotation vector (axis * angle)."""
    angle_axis = RotationMatrix(R).ToAngleAxis()
    return angle_axis.angle() * angle_axis.axis()


def _result(q, status, iterations, X_desired, X=None) -> IkResult:
    """The result at q; X is FK(q) when the caller has it already."""
    dp, dr = pose_error(forward_kinematics(q) if X is None else X, X_desired)
    return IkResult(np.asarray(q, dtype=float), status, iterations, dp, dr)


def _solve_thesis(X_desired, q0, config: IkConfig, limits: JointLimits) -> IkResult:
    x_d = pose_to_task(X_desired)
    q = np.array(q0, dtype=float)
    f = thesis_residual(q, x_d)
    for it in range(config.max_iterations + 1):
        if np.max(np.abs(f)) <= config.tolerance:
            status = IkStatus.CONVERGED
            if config.respect_joint_limits and not limits.contains(q, margin=1e-9):
                status = IkStatus.JOINT_LIMITS
            return _result(q, status, it, X_desired)
        if it == config.max_iterations:
            break
        J = np.empty((6, 6))
        for j in range(6):
            q_step = q.copy()
            q_step[j] += config.fd_step
            J[:, j] = (thesis_residual(q_step, x_d) - f) / config.fd_step
        try:
            dq = np.linalg.solve(J, f)
        except np.linalg.LinAlgError:
            return _result(q, IkStatus.DIVERGED, it, X_desired)
        q = q - dq
        if not np.all(np.isfinite(q)) or np.max(np.abs(q - q0)) > 4.0 * math.pi:
            return _result(q, IkStatus.DIVERGED, it + 1, X_desired)
        f = thesis_residual(q, x_d)
    return _result(q, IkStatus.MAX_ITERATIONS, config.max_iterations, X_desired)


def _dls_iterate(X_desired, q, config: IkConfig, limits: JointLimits, max_iterations: int):
    """Damped-least-squares iterations from q. Returns (q, FK(q), iterations, stalled)."""
    damping = config.damping**2 * np.eye(6)
    last_cost = math.inf
    stall = 0
    for it in range(max_iterations + 1):
        frames, X = _joint_frames(q)
        e = np.concatenate(
            [_rotation_vector(X_desired[:3, :3] @ X[:3, :3].T), X_desired[:3, 3] - X[:3, 3]]
        )
        converged = (
            max(float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))) <= config.tolerance
        )
        if (converged and it >= config.min_iterations) or it == max_iterations:
            return q, X, it, False
        cost = float(e @ e)
        stall = stall + 1 if cost > (1.0 - 1e-4) * last_cost else 0
        if stall >= 4:
            return q, X, it, True
        last_cost = min(cost, last_cost)
        J = _jacobian_from_frames(frames, X)
        free = np.ones(6, dtype=bool)
        for _ in range(2):
            # Joints pushed against a limit are held there; the free ones make up for them.
            Jf = J[:, free]
            dq = np.zeros(6)
            dq[free] = Jf.T @ np.linalg.solve(Jf @ Jf.T + damping, e)
            step = float(np.max(np.abs(dq)))
            if step > config.max_step:
                dq *= config.max_step / step
            if not config.respect_joint_limits:
                break
            q_new = q + dq
            blocked = ((q_new < limits.lower) | (q_new > limits.upper)) & free
            if not np.any(blocked):
                break
            free &= ~blocked
        q = q + dq
        if config.respect_joint_limits:
            q = limits.clip(q)
    raise AssertionError("unreachable: the loop returns at it == max_iterations")


def _solve_robust(
    X_desired, q0, config: IkConfig, limits: JointLimits, diagnose: bool = True
) -> IkResult:
    q = np.array(q0, dtype=float)
    if config.respect_joint_limits:
        q = limits.clip(q)
    q, X, it, stalled = _dls_iterate(X_desired, q, config, limits, config.max_iterations)
    result = _result(q, IkStatus.CONVERGED, it, X_desired, X)
    if max(result.position_error, result.rotation_error) <= config.tolerance:
        return result
    result.status = IkStatus.MAX_ITERATIONS
    if stalled:
        # Stuck: against the joint limits if the same target is reached without them, else
        # outside the workspace.
        result.status = IkStatus.UNREACHABLE
        if config.respect_joint_limits and diagnose:
            free = _solve_robust(
                X_desired, q, dataclasses.replace(config, respect_joint_limits=False), limits
            )
            if free.success:
                result.status = IkStatus.JOINT_LIMITS
    return result


IK_METHODS = {"thesis": _solve_thesis, "robust": _solve_robust}


def solve_ik(
    X_desired: np.ndarray,
    q_seed: np.ndarray,
    config: IkConfig = IkConfig(),
    limits: JointLimits = ARM_JOINT_LIMITS,
    diagnose: bool = True,
) -> IkResult:
    """Joint positions q (rad) that put the palm frame at X_desired (4x4, in T), from q_seed.

    Never raises for an unreachable target: the result's ``status`` says what happened.
    diagnose=False: a failed "robust" solve that stalled is reported UNREACHABLE without the
    second solve (without the joint limits) that tells JOINT_LIMITS from it; q and success
    are the same (the planner's scans, which read only those: a third of their solves)."""
    X_desired = np.asarray(X_desired, dtype=float)
    if config.method == "robust":
        return _solve_robust(X_desired, q_seed, config, limits, diagnose)
    return IK_METHODS[config.method](X_desired, q_seed, config, limits)
