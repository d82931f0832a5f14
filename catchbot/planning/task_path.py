"""The thesis's task-space path (section 5.2.3): cubics in the six task components of the palm
pose to the catch pose, a hold and the drop pose (TaskPlan), and the joint path that follows it
by one IK solve per control step (JointPath, TaskPathFollower; Appendix A)."""

import dataclasses

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from catchbot.kinematics import (
    ARM_JOINT_LIMITS,
    IkConfig,
    IkStatus,
    JointLimits,
    pose_to_task,
    solve_ik,
    task_to_pose,
    wrap_angle,
)
from catchbot.planning.config import PlanConfig, arm_times


def _near(angles: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """The angles shifted by multiples of 2 pi to be nearest to reference (short way round)."""
    return reference + wrap_angle(angles - reference)


@dataclasses.dataclass(frozen=True)
class TaskPlan:
    """A plan in task space: the 6 components (theta, phi, gamma, px, py, pz) of the palm pose in
    T against time, as one PiecewisePolynomial (cubic segments with zero end velocities)."""

    t_catch: float  # s, when the ball reaches the catch point (simulation time)
    X_TP_catch: np.ndarray
    X_TP_drop: np.ndarray
    path: PiecewisePolynomial | None  # None in a joint-space plan (CatchPlan.X_TP)
    t_drop: float  # s, when the palm reaches the drop pose (the hand opens later: CatchPhases)

    def X_TP(self, t: float) -> np.ndarray:
        """The desired palm pose at time t (held at the ends outside the path's span)."""
        t = min(max(t, self.path.start_time()), self.path.end_time())
        return task_to_pose(self.path.value(t).ravel())


def plan_task_path(
    t0: float,
    x0: np.ndarray,
    t_catch: float,
    X_TP_catch: np.ndarray,
    x_drop: np.ndarray,
    config: PlanConfig,
    xdot0: np.ndarray | None = None,
) -> TaskPlan:
    """The thesis's profile: a cubic from x0 at t0 to the catch pose at t_catch, hold for
    config.hold_s, a cubic to the drop pose over config.drop_duration_s, then hold.

    xdot0 (zero by default, as in the thesis) lets a re-plan start from a moving pose."""
    if not t_catch > t0:
        raise ValueError(f"the catch time {t_catch:.3f} s is not after the start {t0:.3f} s")
    x_catch = pose_to_task(X_TP_catch)
    x_catch[:3] = _near(x_catch[:3], x0[:3])
    x_drop = np.array(x_drop, dtype=float)
    x_drop[:3] = _near(x_drop[:3], x_catch[:3])
    t_hold_end, t_drop = arm_times(t_catch, config)
    breaks = [t0, t_catch, t_hold_end, t_drop]
    samples = np.column_stack([x0, x_catch, x_catch, x_drop])
    dots = np.zeros_like(samples)
    if xdot0 is not None:
        dots[:, 0] = xdot0
    path = PiecewisePolynomial.CubicHermite(breaks, samples, dots)
    return TaskPlan(
        t_catch=t_catch,
        X_TP_catch=np.asarray(X_TP_catch),
        X_TP_drop=task_to_pose(x_drop),
        path=path,
        t_drop=t_drop,
    )


@dataclasses.dataclass
class JointPath:
    """Joint positions that follow a task path, one IK solve per control step."""

    times: np.ndarray  # s, (N,)
    q: np.ndarray  # rad, (N, 6)
    iterations: np.ndarray  # IK iterations per step, (N,)
    status: IkStatus  # CONVERGED when every step converged
    failed_at: float | None = None  # s, the first step that did not converge

    @property
    def success(self) -> bool:
        return self.status is IkStatus.CONVERGED

    def trajectory(self) -> PiecewisePolynomial:
        """q(t), linear between the control steps; its derivative is the finite-difference
        velocity that Appendix A feeds the PD law."""
        return PiecewisePolynomial.FirstOrderHold(self.times, self.q.T)


class TaskPathFollower:
    """Appendix A's follower: the joint path that follows a task path, one IK solve at each
    control step t0, t0 + dt, ..., t1, each from the last step's solution, made when a time at
    or past it is first asked for. So a plan need not solve its whole path up front: a re-plan
    is one new cubic (replan_task_space). The steps are solved in order whatever order the
    times are asked in, so the path is the same whoever asks first (and equals
    track_task_path's, which solves them all). Where a step does not converge the follower
    holds the last solution from then on; ``status`` and ``failed_at`` say so.

    Read as q(t), Drake's first-order hold of the solved steps, grown a segment at a time
    (JointPath.trajectory()'s interface: start_time, end_time, value, EvalDerivative, whose
    first derivative is the finite-difference velocity Appendix A feeds the PD law)."""

    def __init__(
        self,
        plan: TaskPlan,
        q_seed: np.ndarray,
        t0: float,
        t1: float,
        dt: float,
        ik: IkConfig = IkConfig(),
        limits: JointLimits = ARM_JOINT_LIMITS,
    ):
        self.task, self._ik, self._limits = plan, ik, limits
        n = int(round((t1 - t0) / dt)) + 1
        self.times = t0 + dt * np.arange(n)  # s: every step of the path, solved or not
        self._q = np.empty((n, 6))
        self._iterations = np.zeros(n, dtype=int)
        self._q_last = np.array(q_seed, dtype=float)
        self._X_prev = None
        self._path = None  # PiecewisePolynomial: the first-order hold of the solved steps
        self.solved = 0  # steps solved so far (from the first)
        self.status = IkStatus.CONVERGED  # of the steps solved so far
        self.failed_at: float | None = None  # s, the step that did not converge

    @property
    def q(self) -> np.ndarray:
        """rad, (solved, 6): the solutions so far."""
        return self._q[: self.solved]

    @property
    def iterations(self) -> np.ndarray:
        """IK iterations of each step solved so far (0: a hold, no solve)."""
        return self._iterations[: self.solved]

    @property
    def success(self) -> bool:
        """No step solved so far failed."""
        return self.status is IkStatus.CONVERGED

    def solve_through(self, i: int) -> None:
        """Solve the steps up to index i (clipped to the path), unless one has failed."""
        i = min(i, len(self.times) - 1)
        while self.solved <= i and self.failed_at is None:
            k = self.solved
            X_d = self.task.X_TP(self.times[k])
            if self._X_prev is None or not np.array_equal(X_d, self._X_prev):
                result = solve_ik(X_d, self._q_last, self._ik, self._limits)
                if not result.success:
                    self.status, self.failed_at = result.status, float(self.times[k])
                    return
                self._iterations[k] = result.iterations
                self._q_last, self._X_prev = result.q, X_d
            # (Else a hold: the same target, the same solution.)
            self._q[k] = self._q_last
            self.solved += 1
            if self.solved == 2:
                self._path = PiecewisePolynomial.FirstOrderHold(self.times[:2], self._q[:2].T)
            elif self.solved > 2:
                self._path.AppendFirstOrderSegment(self.times[k], self._q[k])

    def trajectory(self) -> "TaskPathFollower":
        return self

    def start_time(self) -> float:
        return float(self.times[0])

    def end_time(self) -> float:
        return float(self.times[-1])

    def _solved_path(self, t: float):
        """The solved steps' first-order hold (Drake's PiecewisePolynomial), solved past t;
        None while fewer than two steps are solved."""
        n = len(self.times)
        k = int(np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, max(n - 2, 0)))
        self.solve_through(k + 1)
        return self._path

    def _held(self, path, t: float) -> bool:
        """Whether the follower holds its last solution at t: past the last solved step after a
        failure (or on a path of one step)."""
        return (
            path is None
            or t > path.end_time()
            or (self.failed_at is not None and t >= path.end_time())
        )

    def value(self, t: float) -> np.ndarray:
        """q(t) (6, 1), held at the ends."""
        t = min(max(t, self.start_time()), self.end_time())
        path = self._solved_path(t)
        return self._q_last.reshape(6, 1) if self._held(path, t) else path.value(t)

    def EvalDerivative(self, t: float, derivative_order: int = 1) -> np.ndarray:
        """The derivative of q(t) (6, 1), as the path's first-order hold gives it (the
        segment's slope; zero for order 2 and above), zero where the follower holds."""
        t = min(max(t, self.start_time()), self.end_time())
        path = self._solved_path(t)
        if self._held(path, t):
            return self.value(t) if derivative_order == 0 else np.zeros((6, 1))
        return path.EvalDerivative(t, derivative_order)


def track_task_path(
    plan: TaskPlan,
    q_seed: np.ndarray,
    t0: float,
    t1: float,
    dt: float,
    ik: IkConfig = IkConfig(),
    limits: JointLimits = ARM_JOINT_LIMITS,
) -> JointPath:
    """Solve the IK at every step t0, t0 + dt, ..., t1 along the plan, each from the last solution.

    Stops at the first step that does not converge (its status is returned); the path up to it
    is kept."""
    follower = TaskPathFollower(plan, q_seed, t0, t1, dt, ik, limits)
    follower.solve_through(len(follower.times) - 1)
    k = follower.solved
    return JointPath(
        follower.times[:k].copy(),
        follower.q.copy(),
        follower.iterations.copy(),
        follower.status,
        follower.failed_at,
    )
