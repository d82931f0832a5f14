"""Catch planning (thesis section 5.2.2-5.2.3): the catch pose, the task-space cubic profile to
it, to the drop pose, and the joint path that follows it by IK at the control rate.

Pure math on numpy and Drake's PiecewisePolynomial; no systems. Poses of the palm frame P are
4x4 arrays in the thesis frame T (``arm_base``), since the thesis interpolates the ZXZ Euler
angles of R_TP; inputs about the ball are in the world W."""

import dataclasses
import functools
import math

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from catchbot.ballistics import FLOOR_Z
from catchbot.dynamics import plan_torque_ratio
from catchbot.kinematics import (
    ARM_JOINT_LIMITS,
    MAX_REACH_M,
    R_W_T,
    IkConfig,
    IkStatus,
    JointLimits,
    _cross3,
    forward_kinematics,
    forward_kinematics_batch,
    geometric_jacobian,
    geometric_jacobian_of_frames,
    joint_frames,
    pose_error,
    pose_to_task,
    shoulder_excess_deg,
    shoulder_frames,
    solve_ik,
    task_to_pose,
    wrap_angle,
)


@dataclasses.dataclass
class PlanConfig:
    """The thesis's catch and drop rules (section 5.2, 6.1, Appendix A)."""

    hold_s: float = 0.2  # s at the catch pose after t_catch
    drop_duration_s: float = 1.0  # s of the cubic from the catch pose to the drop pose
    # Drop pose: Euler angles (theta, phi, gamma) of the start pose plus this offset (rad) ...
    drop_euler_offset: list[float] = dataclasses.field(default_factory=lambda: [0.3, 0.2, -2.5])
    # ... and this palm position in T (m), i.e. W (0.3, 0.35, -0.3).
    drop_position_T: list[float] = dataclasses.field(default_factory=lambda: [0.3, -0.3, -0.35])
    # The palm's side vector y_P is kept along this direction of T during the catch.
    side_T: list[float] = dataclasses.field(default_factory=lambda: [-1.0, 0.0, 0.0])
    # How the arm moves: "joint", a cubic in the joint angles from the start to the IK solution
    # of the catch pose, a hold, and a cubic to the drop pose's (a human-like reach that keeps
    # every joint inside its range); or "task", the thesis's cubics in the task components
    # (section 5.2.3) with an IK solve at every control step (within human ranges the straight
    # task-space path leaves them on the way: the wrist would have to fold back).
    path_space: str = "joint"
    # deg; rolls of the palm about its normal from side_T to try. The thesis: [0].
    catch_rolls_deg: list[float] = dataclasses.field(
        default_factory=lambda: [
            0.0,
            30.0,
            60.0,
            90.0,
            120.0,
            150.0,
            180.0,
            -150.0,
            -120.0,
            -90.0,
            -60.0,
            -30.0,
        ]
    )
    # Which roll: "best", the one whose palm turns least from facing the ball (the rule's
    # orientation, or the nearest the joint ranges allow) among those whose path is reachable
    # and keeps the ball's path min_clearance_m from the arm's links, the clearance breaking
    # ties; "first", the first whose path is reachable, in the order given (the thesis's).
    roll_choice: str = "best"
    min_clearance_m: float = 0.01  # m, ball surface to the arm's links (catchbot.clearance)
    # Where on the ball's path the catch is: "plane", where it crosses the catch plane (the
    # thesis's rule); "path", that point if the arm can catch there, else the point of the
    # predicted path nearest a comfortable reach that it can (plan_along_path).
    catch_point: str = "plane"
    path_step_s: float = 0.02  # s between the path's candidate points
    path_min_lead_s: float = 0.35  # s: the least time the arm is given to reach a point
    # s: the least time left to the plane's own crossing for it to be the path's first
    # candidate; sooner, only the path's points from path_min_lead_s on are tried. 0 (the
    # plane's crossing first whenever it is ahead, as the plane's rule plans it) keeps every
    # catch of the plane's rule on the maps' off-plane throws, where 0.35 (before 2026-12-21)
    # lost 20 of the 5.2 m/s map's 2,000 (README, "At the thesis's speed alone").
    plane_min_lead_s: float = 0.0
    path_candidates: int = 6  # how many of the path's points are planned for, at most
    # Before the search for a joint-space catch whose rule's pose is out of reach, a quick fit
    # of the palm's position alone (planning._position_reachable, the path's candidates'
    # check): out of reach at once if it does not reach the point. False: the whole search
    # (every roll's IK scan, then the free-roll fits) decides every point, at seconds a point.
    position_check: bool = True
    # A cushioning catch (joint-space plans only): the palm meets the ball moving along the
    # ball's velocity at this fraction of its speed (0: at rest, the thesis's), then brakes to
    # rest at a constant rate over cushion_stroke_m along the ball's path, so the hand takes
    # the ball at (1 - fraction) of its speed and stops it over the stroke, as a human catcher's
    # hand "gives" (see cushion_motion).
    cushion_speed_fraction: float = 0.0
    cushion_stroke_m: float = 0.1  # m
    cushion_runup_m: float = 0.04  # m along the ball's path to speed up from rest to the catch
    # Where the scenario applies the motors' torque limits (Scenario.apply_torque_limits): rank
    # the plans whose motion needs more torque than a limit (inverse dynamics, catchbot.
    # dynamics) after those within them; false: the limits only clamp the motors.
    check_torques: bool = True
    # Keep the shoulder within the human shoulder's ranges (kinematics.SHOULDER_RANGES_DEG,
    # measured by kinematics.shoulder_excess_deg along the path): the free-roll fit weighs its
    # excess, knots bring a joint path back within, and plans still outside rank after those
    # within; false: the shoulder keeps only the model's joint ranges.
    shoulder_ranges: bool = True

    def validate(self) -> None:
        for name in ("hold_s", "drop_duration_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"plan {name} must be a positive number of seconds, got {value}")
        for name in ("drop_euler_offset", "drop_position_T", "side_T"):
            value = getattr(self, name)
            if len(value) != 3 or not all(math.isfinite(v) for v in value):
                raise ValueError(f"plan {name} must be 3 finite numbers, got {value}")
        rolls = self.catch_rolls_deg
        if not 1 <= len(rolls) <= 12 or not all(math.isfinite(r) and abs(r) <= 180 for r in rolls):
            raise ValueError(
                f"plan catch_rolls_deg must be 1 to 12 angles in [-180, 180] deg, got {rolls}"
            )
        for name, low, high in (
            ("path_step_s", 0.005, 0.2),
            ("path_min_lead_s", 0.05, 2.0),
            ("plane_min_lead_s", 0.0, 2.0),
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and low <= value <= high):
                raise ValueError(f"plan {name} must be in [{low:g}, {high:g}] s, got {value}")
        if not 1 <= self.path_candidates <= 50:
            raise ValueError(f"plan path_candidates must be in [1, 50], got {self.path_candidates}")
        for name, allowed in (
            ("path_space", PATH_SPACES),
            ("roll_choice", ROLL_CHOICES),
            ("catch_point", CATCH_POINTS),
        ):
            if getattr(self, name) not in allowed:
                raise ValueError(
                    f"plan {name} must be one of {list(allowed)}, got {getattr(self, name)!r}"
                )
        if not (math.isfinite(self.min_clearance_m) and 0.0 <= self.min_clearance_m <= 0.2):
            raise ValueError(
                f"plan min_clearance_m must be in [0, 0.2] m, got {self.min_clearance_m}"
            )
        if not (
            math.isfinite(self.cushion_speed_fraction) and 0.0 <= self.cushion_speed_fraction <= 0.9
        ):
            raise ValueError(
                f"plan cushion_speed_fraction must be in [0, 0.9], got "
                f"{self.cushion_speed_fraction}"
            )
        for name in ("cushion_stroke_m", "cushion_runup_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.01 <= value <= 0.3):
                raise ValueError(f"plan {name} must be in [0.01, 0.3] m, got {value}")
        if self.cushion_speed_fraction > 0.0 and self.path_space != "joint":
            raise ValueError(
                "a cushioning catch (plan cushion_speed_fraction > 0) needs "
                "plan path_space 'joint'; the thesis's task-space path stops at "
                "the catch pose"
            )


PATH_SPACES = ("joint", "task")
ROLL_CHOICES = ("best", "first")
CATCH_POINTS = ("plane", "path")


def thesis_plan() -> PlanConfig:
    """The thesis's rule and method: the palm's side along side_T (no roll), task-space cubics."""
    return PlanConfig(path_space="task", catch_rolls_deg=[0.0], roll_choice="first")


def catch_rotation(v_WBall, side_T=(-1.0, 0.0, 0.0), roll: float = 0.0) -> np.ndarray:
    """R_TP of the catch (section 5.2.2): the palm normal z_P against the ball's velocity, the side
    vector y_P along side_T (the thesis's (-1, 0, 0) in T), then turned by `roll` (rad) about
    z_P.

    Appendix A uses side_T as is, which is orthogonal to the normal only when the ball has no
    x velocity (true of every thesis throw); here it is made orthogonal to the normal first
    (Gram-Schmidt), which changes nothing for those throws."""
    v_T = R_W_T.T @ np.asarray(v_WBall, dtype=float)
    speed = float(np.linalg.norm(v_T))
    if not speed > 0.0:
        raise ValueError("the ball's velocity at the catch is zero; no palm normal")
    z = -v_T / speed
    y = np.asarray(side_T, dtype=float)
    y = y - z * float(y @ z)
    norm = float(np.linalg.norm(y))
    if norm < 1e-6:
        raise ValueError("the ball flies along the palm's side vector; the catch pose is undefined")
    y /= norm
    x = np.cross(y, z)
    if roll:
        x, y = math.cos(roll) * x + math.sin(roll) * y, math.cos(roll) * y - math.sin(roll) * x
    return np.column_stack([x, y, z])


def catch_pose(p_WCatch, v_WBall, side_T=(-1.0, 0.0, 0.0), roll: float = 0.0) -> np.ndarray:
    """X_TP of the catch: the palm frame at the catch point, oriented by :func:`catch_rotation`."""
    X = np.eye(4)
    X[:3, :3] = catch_rotation(v_WBall, side_T, roll)
    X[:3, 3] = R_W_T.T @ np.asarray(p_WCatch, dtype=float)
    return X


def _last_frames():
    """frames_at(q) -> joint_frames(q), kept for the last q: a least-squares fit evaluates its
    Jacobian where it has just evaluated its residual, so both come from one forward
    kinematics (the same numbers; the fits were most of an unreachable throw's time)."""
    last: dict = {}

    def frames_at(q):
        key = np.asarray(q, dtype=float).tobytes()
        if key not in last:
            last.clear()
            last[key] = joint_frames(q)
        return last[key]

    return frames_at


def nearest_reachable_pose(
    X_TP: np.ndarray,
    seeds,
    ik: IkConfig = IkConfig(),
    limits: JointLimits = ARM_JOINT_LIMITS,
    position_weight: float = 1000.0,
) -> tuple[np.ndarray | None, float]:
    """The pose nearest X_TP that the arm reaches, with the palm's position exact.

    Tries the robust IK from each seed; where the exact pose is out of reach (the thesis's corner
    throws are: the ball's direction there asks for an orientation the wrist cannot give), a
    bounded least-squares fit (scipy) puts the palm at the position and turns it as near to the
    orientation as the joint limits allow. Returns (X_TP reachable, orientation shortfall rad),
    or (None, inf) when even the position is out of reach."""
    from scipy.optimize import least_squares

    robust = dataclasses.replace(ik, method="robust")
    best: tuple[np.ndarray | None, float] = (None, math.inf)
    p_d, R_d = X_TP[:3, 3], X_TP[:3, :3]

    frames_at = _last_frames()

    def residual(q):
        X = frames_at(q)[1]
        return np.concatenate(
            [position_weight * (X[:3, 3] - p_d), (X[:3, :3] - R_d).ravel() / math.sqrt(2.0)]
        )

    def jacobian(q):  # analytic: d p / dq = J_v, d R / dq_i = [w_i]x R
        frames, X = frames_at(q)
        J = geometric_jacobian_of_frames(frames, X)
        R = X[:3, :3]
        dR = np.stack([np.cross(J[:3, i], R, axis=0) for i in range(6)], axis=-1)
        return np.vstack([position_weight * J[3:], dR.reshape(9, 6) / math.sqrt(2.0)])

    for seed in seeds:
        result = solve_ik(X_TP, seed, robust, limits, diagnose=False)
        if result.success:
            return X_TP, 0.0
        q0 = limits.clip(np.asarray(seed, dtype=float))
        fit = least_squares(
            residual,
            q0,
            jac=jacobian,
            bounds=(limits.lower, limits.upper),
            xtol=1e-9,
            ftol=1e-9,
            gtol=1e-9,
            max_nfev=300,
        )
        X = forward_kinematics(fit.x)
        dp, dr = pose_error(X, X_TP)
        if dp <= ik.tolerance and dr < best[1]:
            best = (X, dr)
    return best


def drop_task(start_task: np.ndarray, config: PlanConfig) -> np.ndarray:
    """The drop pose as task components: start Euler angles + offset, fixed position (App. A)."""
    x = np.array(start_task, dtype=float)
    x[:3] += np.asarray(config.drop_euler_offset)
    x[3:] = config.drop_position_T
    return x


def _near(angles: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """The angles shifted by multiples of 2 pi to be nearest to reference (short way round)."""
    return reference + wrap_angle(angles - reference)


@dataclasses.dataclass
class TaskPlan:
    """A plan in task space: the 6 components (theta, phi, gamma, px, py, pz) of the palm pose in
    T against time, as one PiecewisePolynomial (cubic segments with zero end velocities)."""

    t_catch: float  # s, when the ball reaches the catch point (simulation time)
    X_TP_catch: np.ndarray
    X_TP_drop: np.ndarray
    path: PiecewisePolynomial | None  # None in a joint-space plan (CatchPlan.X_TP)
    t_release: float  # s, end of the move to the drop pose

    def X_TP(self, t: float) -> np.ndarray:
        """The desired palm pose at time t (held at the ends outside the path's span)."""
        t = min(max(t, self.path.start_time()), self.path.end_time())
        return task_to_pose(self.path.value(t).ravel())


def arm_times(t_catch: float, config: PlanConfig) -> tuple[float, float]:
    """(s) when the arm stops holding the catch pose and when it reaches the drop pose."""
    t_hold_end = t_catch + config.hold_s
    return t_hold_end, t_hold_end + config.drop_duration_s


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
    t_hold_end, t_release = arm_times(t_catch, config)
    breaks = [t0, t_catch, t_hold_end, t_release]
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
        t_release=t_release,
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


@dataclasses.dataclass
class CatchPlan:
    """The whole plan of one catch: the task path and the joint path that follows it."""

    task: TaskPlan
    joints: JointPath | TaskPathFollower
    # rad: how far the catch orientation had to turn from the thesis's rule (palm normal against
    # the ball) to be within reach; 0 inside the workspace, inf when even the position is not.
    orientation_shortfall: float
    # A joint-space plan's q(t) (cubics), None for a task-space plan (its joint path is the IK's).
    joint_cubic: PiecewisePolynomial | None = None
    roll_deg: float = 0.0  # the palm's roll about its normal from the rule's side vector
    clearance_m: float = math.nan  # the ball's path to the arm's links (nan: not measured)
    # The largest |torque| / limit the motion needs (catchbot.dynamics; nan: not measured).
    torque_ratio: float = math.nan
    # deg, the most the path takes the shoulder outside its human ranges (nan: not measured).
    shoulder_excess_deg: float = math.nan
    # rad, the catch pose's IK solution where only the catch pose was checked (a re-planned
    # task path, replan_task_space: its joint path is solved as the arm follows it).
    q_catch: np.ndarray | None = None

    @property
    def success(self) -> bool:
        """Every step of the path, the drop included, has an IK solution."""
        return self.joints.success and math.isfinite(self.orientation_shortfall)

    @property
    def reaches_catch(self) -> bool:
        """The path has IK solutions up to the catch (a failure later, on the way to the drop,
        leaves a catch without the drop; the hold that follows the catch cannot fail)."""
        return (
            math.isfinite(self.orientation_shortfall)
            and len(self.joints.times) > 0
            and self.joints.times[-1] >= self.task.t_catch
        )

    def trajectory(self) -> PiecewisePolynomial:
        """q(t) the arm follows: the joint cubics, or the IK's path linear between steps."""
        return self.joint_cubic if self.joint_cubic is not None else self.joints.trajectory()

    def X_TP(self, t: float) -> np.ndarray:
        """The palm pose the plan asks for at t (in T): the task path's, or FK of q(t)."""
        if self.joint_cubic is None:
            return self.task.X_TP(t)
        cubic = self.joint_cubic
        return forward_kinematics(
            cubic.value(min(max(t, cubic.start_time()), cubic.end_time())).ravel()
        )

    def X_TP_at(self, times) -> np.ndarray:
        """X_TP(t) (N, 4, 4) at each of the times (s), as X_TP (one FK for all of them on a
        joint-space plan)."""
        if self.joint_cubic is None:
            return np.array([self.task.X_TP(t) for t in times])
        cubic = self.joint_cubic
        clipped = np.clip(np.asarray(times, dtype=float), cubic.start_time(), cubic.end_time())
        return forward_kinematics_batch(cubic.vector_values(clipped).T)

    def continuation(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(start velocity, drop) for a re-plan at t that continues this plan: the task rates
        and the drop's task components (task space), or q' and the drop's q (joint space)."""
        path = self.joint_cubic if self.joint_cubic is not None else self.task.path
        return (
            path.EvalDerivative(min(t, path.end_time()), 1).ravel(),
            path.value(path.end_time()).ravel(),
        )


def plan_catch(
    q_start: np.ndarray,
    t0: float,
    t_catch: float,
    p_WCatch,
    v_WCatch,
    config: PlanConfig,
    ik: IkConfig = IkConfig(),
    dt: float = 1e-3,
    limits: JointLimits = ARM_JOINT_LIMITS,
    start_velocity: np.ndarray | None = None,
    drop: np.ndarray | None = None,
    clearance=None,
    torque_limits=None,
    position_checked: bool = False,
) -> CatchPlan:
    """Plan the catch and the drop from the arm at q_start at time t0, and sample its joint
    path every dt seconds: in task space (Appendix A's plan, an IK solve at every step) or in
    joint space (config.path_space).

    The palm faces the ball (the thesis's rule) turned by each of config.catch_rolls_deg about
    its normal; where a roll's pose is out of reach, the palm still goes to the catch point,
    turned as near to the rule's orientation as the joint ranges allow (see
    :func:`nearest_reachable_pose`; the shortfall is reported). config.roll_choice picks the
    roll. clearance(q_of_t, t_catch, p_WCatch, v_WCatch) -> m, if given (an
    catchbot.clearance.ArmClearance's path_clearance), measures how near the ball's path comes to
    the arm's links; without it every roll counts as clear. torque_limits (N m, JOINT_NAMES
    order), if given, rank a joint-space plan whose motion needs more than them (inverse
    dynamics, catchbot.dynamics) after every clear plan that does not.

    A re-plan during the flight passes the velocity the arm has and the first plan's drop (see
    CatchPlan.continuation: task rates and task components, or q' and q); by default both are
    those of a start at rest, the drop pose from the start's (the thesis's rule).

    A joint-space plan whose first roll's pose is out of reach first tries the point itself
    (_position_reachable, with config.position_check; position_checked: the caller has) and
    is out of reach at once if that fit does not reach it."""
    if float(np.linalg.norm(p_WCatch)) > MAX_REACH_M + ik.tolerance:
        # Beyond any palm position: out of reach without an IK solve (the search costs seconds).
        return _plan_joint_space(
            np.asarray(q_start, dtype=float),
            t0,
            t_catch,
            None,
            math.inf,
            None,
            config,
            dt,
            start_velocity,
        )
    x_start = pose_to_task(forward_kinematics(q_start))
    poses = [
        (float(roll), catch_pose(p_WCatch, v_WCatch, config.side_T, math.radians(roll)))
        for roll in config.catch_rolls_deg
    ]

    def measured(plan, roll):
        plan.roll_deg = roll
        if config.roll_choice == "best" and plan.reaches_catch and clearance is not None:
            plan.clearance_m = clearance(plan.trajectory(), t_catch, p_WCatch, v_WCatch)
        if config.shoulder_ranges and plan.reaches_catch and math.isnan(plan.shoulder_excess_deg):
            # (A joint-space plan has it already: _plan_joint_space measured its final path.)
            plan.shoulder_excess_deg = path_shoulder_excess_deg(plan.trajectory())
        if torque_limits is not None and plan.reaches_catch and plan.joint_cubic is not None:
            cubic = plan.joint_cubic
            plan.torque_ratio = plan_torque_ratio(
                cubic, cubic.start_time(), cubic.end_time(), torque_limits
            )
        return plan

    if config.path_space == "task":
        x_drop = drop if drop is not None else drop_task(x_start, config)
        candidates = []
        for roll, X_catch in poses:
            plan = measured(
                _plan_pose(
                    q_start,
                    t0,
                    x_start,
                    t_catch,
                    X_catch,
                    x_drop,
                    config,
                    ik,
                    dt,
                    limits,
                    start_velocity,
                ),
                roll,
            )
            if config.roll_choice == "first" and plan.success:
                return plan
            candidates.append(plan)
        return (
            candidates[0]
            if config.roll_choice == "first"
            else min(candidates, key=lambda plan: _roll_cost(plan, config))
        )

    q_start = np.asarray(q_start, dtype=float)
    q_drop = (
        drop
        if drop is not None
        else _drop_configuration(drop_task(x_start, config), q_start, ik, limits)
    )
    seeds = [q_start] + ([np.asarray(q_drop)] if q_drop is not None else [])

    def joint_plan(q_catch, shortfall, roll):
        return measured(
            _plan_joint_space(
                q_start,
                t0,
                t_catch,
                q_catch,
                shortfall,
                q_drop,
                config,
                dt,
                start_velocity,
                v_WCatch,
                limits,
            ),
            roll,
        )

    # First the rolls whose pose the arm reaches exactly (each IK seeded by the last roll's
    # solution: the rolls are neighbours); the costlier nearest-reachable fits only when none
    # of those is clear of the arm.
    # (A converging solve takes a few iterations from a near seed; the scan gives up sooner.)
    scan = dataclasses.replace(ik, max_iterations=min(ik.max_iterations, SCAN_ITERATIONS))
    candidates, last = [], None
    for i, (roll, X_catch) in enumerate(poses):
        q = _exact_configuration(
            X_catch, ([last] if last is not None else []) + seeds, scan, limits
        )
        if (
            q is None
            and i == 0
            and config.position_check
            and not position_checked
            and not _position_reachable(p_WCatch, [q_start] + ik_seeds(limits)[:1], ik, limits)
        ):
            # The rule's pose is out of reach and so, by the quick fit, is the point: out of
            # reach without the search (its fits cost seconds; PlanConfig.position_check).
            plan = _plan_joint_space(
                q_start, t0, t_catch, None, math.inf, None, config, dt, start_velocity
            )
            plan.roll_deg = math.nan  # (as the search's own failure reports it)
            return plan
        if q is not None:
            last = q
            plan = joint_plan(q, 0.0, roll)
            if config.roll_choice == "first" and plan.success:
                return plan
            candidates.append(plan)
    if candidates and config.roll_choice == "best":
        best = min(candidates, key=lambda plan: _roll_cost(plan, config))
        if not any(_roll_cost(best, config)[:ROLL_COST_CHECKS]):
            return best
    if config.roll_choice == "first":
        for roll, X_catch in poses:
            if not any(plan.roll_deg == roll for plan in candidates):
                q, shortfall = _nearest_configuration(X_catch, seeds, ik, limits)
                plan = joint_plan(q, shortfall, roll)
                if plan.success:
                    return plan
                candidates.append(plan)
        return candidates[0]
    # No roll's pose is reachable and clear: the palm at the catch point, its normal as near to
    # facing the ball as the joint ranges allow, the roll free.
    R_rule = poses[0][1][:3, :3]
    q, shortfall = nearest_facing_configuration(
        poses[0][1][:3, 3],
        R_rule[:, 2],
        seeds + ik_seeds(limits)[:1],
        ik,
        limits,
        shoulder_ranges=config.shoulder_ranges,
    )
    roll = math.nan
    if q is not None:
        y = forward_kinematics(q)[:3, 1]
        roll = math.degrees(math.atan2(-float(y @ R_rule[:, 0]), float(y @ R_rule[:, 1])))
        roll = math.remainder(roll + float(config.catch_rolls_deg[0]), 360.0)
    candidates.append(joint_plan(q, shortfall, roll))
    return min(candidates, key=lambda plan: _roll_cost(plan, config))


#: m from the shoulder: the reach the path's candidate points are ordered by, nearest first
#: (0.6 of MAX_REACH_M, about the home pose's palm: margin to the workspace's edge on both sides,
#: the arm neither stretched nor folded).
COMFORT_REACH_M = 0.6 * MAX_REACH_M
PATH_MIN_Y_M = 0.1  # m: the path's points in front of the shoulder only (not the body's)
PATH_HORIZON_S = 2.0  # s after the prediction: how far along the path candidates are looked for


def path_candidates(catch, t_now: float, config: PlanConfig, floor_z: float = FLOOR_Z) -> list:
    """The points of catch's predicted path (catchbot.prediction.PredictedCatch with a path)
    the planner may catch at, in the order it tries them: the catch itself (the plane's point)
    if it is at least config.plane_min_lead_s ahead; then the path's points every
    config.path_step_s from config.path_min_lead_s after t_now that are within MAX_REACH_M of
    the shoulder, in front of it (y_W >= PATH_MIN_Y_M) and above the floor, nearest
    COMFORT_REACH_M first; at most config.path_candidates in all."""
    out = [catch] if catch.t >= t_now + config.plane_min_lead_s else []
    times = np.arange(t_now + config.path_min_lead_s, t_now + PATH_HORIZON_S, config.path_step_s)
    p, _ = catch.path.states(times)
    r = np.linalg.norm(p, axis=1)
    ok = (r <= MAX_REACH_M) & (p[:, 1] >= PATH_MIN_Y_M) & (p[:, 2] > floor_z + 0.1)
    ok &= np.abs(times - catch.t) > 0.5 * config.path_step_s  # the plane's point is first
    order = np.flatnonzero(ok)[np.argsort(np.abs(r[ok] - COMFORT_REACH_M), kind="stable")]
    out += [catch.at(float(times[i])) for i in order]
    return out[: config.path_candidates]


def plan_along_path(
    q_start,
    t0: float,
    catch,
    config: PlanConfig,
    ik: IkConfig = IkConfig(),
    dt: float = 1e-3,
    limits: JointLimits = ARM_JOINT_LIMITS,
    clearance=None,
    floor_z: float = FLOOR_Z,
    torque_limits=None,
):
    """(plan, the catch it goes to): plan_catch for each of path_candidates in turn, the first
    whose plan reaches its catch with the path clear of the arm (and within torque_limits, if
    given); if none does, the catch
    itself and its plan (unreachable, or the best that was found there). catch.t must be after
    t0."""
    first = None
    seeds = [np.asarray(q_start, dtype=float)] + ik_seeds(limits)[:1]
    for candidate in path_candidates(catch, t0, config, floor_z):
        if candidate is not catch and not _position_reachable(candidate.p_W, seeds, ik, limits):
            continue  # a cheap fit first: a failing plan_catch searches for seconds
        plan = plan_catch(
            q_start,
            t0,
            candidate.t,
            candidate.p_W,
            candidate.v_W,
            config,
            ik,
            dt,
            limits,
            clearance=clearance,
            torque_limits=torque_limits,
            position_checked=candidate is not catch,
        )
        if first is None:
            first = (plan, candidate)
        if not any(_roll_cost(plan, config)[:ROLL_COST_CHECKS]):
            return plan, candidate
    if first is not None and first[1] is catch:
        return first
    return plan_catch(
        q_start,
        t0,
        catch.t,
        catch.p_W,
        catch.v_W,
        config,
        ik,
        dt,
        limits,
        clearance=clearance,
        torque_limits=torque_limits,
    ), catch


def _position_reachable(p_WCatch, seeds, ik: IkConfig, limits: JointLimits) -> bool:
    """Whether the palm's origin reaches p_WCatch within the limits, its orientation free (a
    bounded fit of at most PATH_CHECK_EVALUATIONS evaluations from each seed)."""
    p_T = R_W_T.T @ np.asarray(p_WCatch, dtype=float)
    q, _ = nearest_facing_configuration(
        p_T,
        -p_T / max(float(np.linalg.norm(p_T)), 1e-9),
        seeds,
        ik,
        limits,
        max_nfev=PATH_CHECK_EVALUATIONS,
    )
    return q is not None


PATH_CHECK_EVALUATIONS = 40


def replan_joint_space(
    plan: CatchPlan,
    q_now: np.ndarray,
    t: float,
    t_catch: float,
    p_WCatch,
    v_WCatch,
    config: PlanConfig,
    ik: IkConfig = IkConfig(),
    dt: float = 1e-3,
    limits: JointLimits = ARM_JOINT_LIMITS,
) -> CatchPlan:
    """A joint-space plan moved to a new catch (a re-measured ball): from the arm at q_now,
    moving as `plan` moves at t, to the configuration that puts the palm at the new catch point
    facing the ball as well as the ranges allow (one fit from plan's catch configuration, the
    roll free: the palm turns little), then `plan`'s drop. Cheap: one IK fit, no roll search."""
    q_old = plan.trajectory().value(plan.task.t_catch).ravel()
    start_velocity, q_drop = plan.continuation(t)
    p_T = R_W_T.T @ np.asarray(p_WCatch, dtype=float)
    n_T = catch_rotation(v_WCatch, config.side_T)[:, 2]
    # (From a near seed a few iterations put the palm on the point; 30 evaluations at most.)
    q_catch, shortfall = nearest_facing_configuration(
        p_T,
        n_T,
        [q_old],
        ik,
        limits,
        max_nfev=REPLAN_EVALUATIONS,
        shoulder_ranges=config.shoulder_ranges,
    )
    new = _plan_joint_space(
        q_now, t, t_catch, q_catch, shortfall, q_drop, config, dt, start_velocity, v_WCatch, limits
    )
    new.roll_deg = plan.roll_deg
    return new


def replan_task_space(
    plan: CatchPlan,
    q_now: np.ndarray,
    t: float,
    t_catch: float,
    p_WCatch,
    v_WCatch,
    config: PlanConfig,
    ik: IkConfig = IkConfig(),
    dt: float = 1e-3,
    limits: JointLimits = ARM_JOINT_LIMITS,
) -> CatchPlan:
    """A task-space plan moved to a new catch (a re-measured ball): the thesis's cubics from the
    palm's pose at q_now, moving as `plan`'s task path moves at t, to the new catch pose (the
    rule's orientation at plan's roll, or the nearest the arm reaches) and `plan`'s drop,
    followed by a TaskPathFollower. Cheap: one IK solve checks the catch pose (seeded by plan's
    catch configuration); the path's own solves are made as the arm follows it, not here, so
    a path that leaves the workspace between two reachable ends is found only then (the
    follower holds its last solution), where plan_catch would have refused it."""
    robust = dataclasses.replace(ik, method="robust")
    start_velocity, x_drop = plan.continuation(t)
    q_now = np.asarray(q_now, dtype=float)
    seed = (
        plan.q_catch
        if plan.q_catch is not None
        else (plan.trajectory().value(plan.task.t_catch).ravel())
    )
    X_catch = catch_pose(p_WCatch, v_WCatch, config.side_T, math.radians(plan.roll_deg))
    result = solve_ik(X_catch, seed, robust, limits, diagnose=False)
    shortfall = 0.0
    if not result.success:
        X_reach, shortfall = nearest_reachable_pose(X_catch, [seed, q_now], ik, limits)
        if X_reach is not None:
            X_catch = X_reach
            result = solve_ik(X_catch, seed, robust, limits, diagnose=False)
    x_start = pose_to_task(forward_kinematics(q_now))
    task = plan_task_path(t, x_start, t_catch, X_catch, x_drop, config, start_velocity)
    follower = TaskPathFollower(task, q_now, t, task.t_release, dt, ik, limits)
    new = CatchPlan(
        task,
        follower,
        shortfall,
        roll_deg=plan.roll_deg,
        q_catch=result.q if result.success else None,
    )
    return new


def _roll_cost(plan: CatchPlan, config: PlanConfig) -> tuple:
    """Order of preference among a throw's rolls: a whole path first, then one whose catch is
    reached; among those, clear of the arm; then within the shoulder's human ranges (where
    config asks); then within the torque limits; then the least shortfall (to 0.5 deg), then
    the least joint travel to the catch (rad, the largest joint's: the slowest reach). Its
    first ROLL_COST_CHECKS entries are the pass/fail checks."""
    clear = not plan.clearance_m < config.min_clearance_m  # nan (not measured) counts as clear
    over_shoulder = plan.shoulder_excess_deg > SHOULDER_TOLERANCE_DEG  # nan counts as within
    over_torque = plan.torque_ratio > 1.0  # nan (not measured) counts as within
    shortfall = (
        round(math.degrees(plan.orientation_shortfall) * 2.0) / 2.0
        if math.isfinite(plan.orientation_shortfall)
        else math.inf
    )
    travel = math.inf
    if plan.reaches_catch:
        q = plan.trajectory()
        travel = float(np.abs(q.value(plan.task.t_catch) - q.value(q.start_time())).max())
    return (
        not plan.success,
        not plan.reaches_catch,
        not clear,
        over_shoulder,
        over_torque,
        shortfall,
        travel,
    )


ROLL_COST_CHECKS = 5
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


#: How many spread-out seeds the joint-space planner's IK tries after the arm's own pose: the
#: catch and drop poses within human ranges are often in another IK branch than the home pose's.
IK_SEEDS = 4
SCAN_ITERATIONS = 20  # IK iterations per seed in the scan over the rolls
TRAVEL_WEIGHT = 0.01  # of the joint travel in nearest_facing_configuration's fit
#: Of the shoulder's excess past its human ranges (rad) in the fits that keep it within them
#: (plan.shoulder_ranges), against the palm normal's error (about its angle, rad) or a joint's
#: move (rad): a degree past a range costs as much as SHOULDER_WEIGHT degrees of either.
SHOULDER_WEIGHT = 30.0
#: deg inside the ranges that the fits aim for, so that the path between the knots stays within.
SHOULDER_MARGIN_DEG = 1.0
#: At most this many knots are added to a joint path to bring its shoulder within the ranges.
SHOULDER_VIAS = 4
#: The joints (JOINT_NAMES' first) that move the shoulder's clinical angles.
SHOULDER_JOINTS = 3
#: s; no knot is added nearer than this to another (the plan's, the catch's among them).
SHOULDER_VIA_GAP_S = 0.02
REPLAN_EVALUATIONS = 30  # of the fit in a re-plan


def ik_seeds(limits: JointLimits, n: int = IK_SEEDS) -> list[np.ndarray]:
    """n joint configurations spread over the limits' box (uniform, from a generator with a
    fixed seed: the same seeds every run)."""
    return list(_ik_seeds(limits, n))


@functools.cache
def _ik_seeds(limits: JointLimits, n: int) -> tuple[np.ndarray, ...]:
    lower, upper = np.asarray(limits.lower), np.asarray(limits.upper)
    points = np.random.default_rng(0).uniform(size=(n, 6))
    return tuple(lower + points * (upper - lower))


def _exact_configuration(
    X_TP: np.ndarray, seeds, ik: IkConfig, limits: JointLimits
) -> np.ndarray | None:
    """Joint angles that put the palm exactly at X_TP, from the first seed (then the
    ik_seeds) whose IK converges; None when none does."""
    for seed in list(seeds) + ik_seeds(limits):
        result = solve_ik(X_TP, seed, ik, limits, diagnose=False)
        if result.success:
            return result.q
    return None


def _nearest_configuration(
    X_TP: np.ndarray, seeds, ik: IkConfig, limits: JointLimits
) -> tuple[np.ndarray | None, float]:
    """Joint angles that put the palm at X_TP's position, turned as near to its orientation
    as the limits allow; and the orientation shortfall (rad; inf, None: no position)."""
    X_reach, shortfall = nearest_reachable_pose(X_TP, seeds, ik, limits)
    if X_reach is None:
        return None, math.inf
    q = _exact_configuration(X_reach, seeds, dataclasses.replace(ik, method="robust"), limits)
    return (q, shortfall) if q is not None else (None, math.inf)


def _shoulder_residual(q: np.ndarray, frames=None) -> float:
    """SHOULDER_WEIGHT times how far (rad) the shoulder at q is past its human ranges less
    SHOULDER_MARGIN_DEG (0 within that margin): a residual of the fits that keep it within.
    frames: joint_frames(q)[0], if the caller has them."""
    excess = shoulder_excess_deg(q, frames) + SHOULDER_MARGIN_DEG
    return SHOULDER_WEIGHT * math.radians(max(excess, 0.0))


def _shoulder_gradient(q: np.ndarray, h: float = 1e-6, frames=None) -> np.ndarray:
    """d _shoulder_residual / dq by central differences (the clinical angles are a piecewise
    closed form of the frames: the plane's limit, the rotation's two ends), over the three
    shoulder joints only: the elbow, forearm and wrist turn neither the upper arm nor the
    forearm's direction about it (tests/test_shoulder.py: but for rounding), so their columns
    are zero. frames: joint_frames(q)[0], if the caller has them. Each difference in joint j
    goes on from q's frames 0..j, which it leaves as they are (the same numbers as a forward
    kinematics from the base: the fits' Jacobians were a fifth of a plan's search)."""
    q = np.asarray(q, dtype=float)
    frames = shoulder_frames(q) if frames is None else frames
    gradient = np.zeros(6)
    for j in range(SHOULDER_JOINTS):
        e = np.zeros(6)
        e[j] = h
        up, down = q + e, q - e
        gradient[j] = (
            _shoulder_residual(up, shoulder_frames(up, frames[: j + 1]))
            - _shoulder_residual(down, shoulder_frames(down, frames[: j + 1]))
        ) / (2 * h)
    return gradient


def nearest_facing_configuration(
    p_TP,
    n_T,
    seeds,
    ik: IkConfig = IkConfig(),
    limits: JointLimits = ARM_JOINT_LIMITS,
    position_weight: float = 1000.0,
    max_nfev: int = 300,
    shoulder_ranges: bool = False,
) -> tuple[np.ndarray | None, float]:
    """Joint angles that put the palm frame's origin at p_TP (m, T) with its normal z_P as near
    to n_T as the limits allow, the roll about the normal free: a bounded least-squares fit
    (scipy, analytic Jacobian) from each seed. With shoulder_ranges the shoulder's excess past
    its human ranges is a residual too (_shoulder_residual): the palm then faces the ball as
    well as those ranges allow. Returns (q, the angle between z_P and n_T, rad), or (None, inf)
    when the position is out of reach."""
    from scipy.optimize import least_squares

    p_d, n_d = np.asarray(p_TP, dtype=float), np.asarray(n_T, dtype=float)

    # A light pull towards the first seed (the arm's pose) picks, of the poses that face the
    # ball equally well, the one with the least travel (it costs ~1e-3 rad of facing).
    q_ref = np.asarray(seeds[0], dtype=float)

    frames_at = _last_frames()

    def residual(q):
        frames, X = frames_at(q)
        parts = [position_weight * (X[:3, 3] - p_d), X[:3, 2] - n_d, TRAVEL_WEIGHT * (q - q_ref)]
        if shoulder_ranges:
            parts.append([_shoulder_residual(q, frames)])
        return np.concatenate(parts)

    def jacobian(q):
        frames, X = frames_at(q)
        J = geometric_jacobian_of_frames(frames, X)
        rows = [position_weight * J[3:], _cross3(J[:3], X[:3, 2]), TRAVEL_WEIGHT * np.eye(6)]
        if shoulder_ranges:
            rows.append(_shoulder_gradient(q, frames=frames)[None, :])
        return np.vstack(rows)

    best: tuple[np.ndarray | None, float] = (None, math.inf)
    for seed in seeds:
        fit = least_squares(
            residual,
            limits.clip(np.asarray(seed, dtype=float)),
            jac=jacobian,
            bounds=(limits.lower, limits.upper),
            xtol=1e-9,
            ftol=1e-9,
            gtol=1e-9,
            max_nfev=max_nfev,
        )
        X = forward_kinematics(fit.x)
        if np.linalg.norm(X[:3, 3] - p_d) <= ik.tolerance:
            angle = math.acos(float(np.clip(X[:3, 2] @ n_d, -1.0, 1.0)))
            if angle < best[1]:
                best = (fit.x, angle)
    return best


def _drop_configuration(
    x_drop: np.ndarray, q_seed: np.ndarray, ik: IkConfig, limits: JointLimits
) -> np.ndarray | None:
    """The joint angles of the drop pose (or the nearest reachable orientation at its
    position); None when its position is out of reach. Kept for the same arguments: every
    first plan of a batch starts from the same pose, so has the same drop (0.06-0.1 s of
    IK each)."""
    q = _cached_drop_configuration(
        tuple(np.asarray(x_drop, dtype=float).tolist()),
        tuple(np.asarray(q_seed, dtype=float).tolist()),
        dataclasses.astuple(ik),
        limits,
    )
    return None if q is None else q.copy()


@functools.lru_cache(maxsize=64)
def _cached_drop_configuration(x_drop: tuple, q_seed: tuple, ik: tuple, limits: JointLimits):
    return _solve_drop_configuration(np.array(x_drop), np.array(q_seed), IkConfig(*ik), limits)


def _solve_drop_configuration(x_drop, q_seed, ik: IkConfig, limits: JointLimits):
    X_drop = task_to_pose(x_drop)
    seeds = [q_seed] + ik_seeds(limits, 4 * IK_SEEDS)  # once a plan: worth more seeds
    q = _exact_configuration(X_drop, seeds, ik, limits)
    return q if q is not None else _nearest_configuration(X_drop, seeds[:4], ik, limits)[0]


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


def _within_shoulder_ranges(cubic, rebuild, limits: JointLimits) -> tuple:
    """(a joint path whose shoulder stays within its human ranges, its excess in deg as
    path_shoulder_excess_deg measures it). Where the path (cubic, a PiecewisePolynomial q(t))
    goes furthest past them, a knot is added with the path's own rate there and the
    configuration nearest the path's that is SHOULDER_MARGIN_DEG within the ranges (a bounded
    least-squares fit), up to SHOULDER_VIAS times; rebuild(vias) is the path through the plan's
    knots and the vias. The path's knots (the catch among them) are kept: a pose past the ranges
    there stays (the pose's fit is what keeps it within: nearest_facing_configuration's
    shoulder_ranges)."""
    from scipy.optimize import least_squares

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
    t_hold_end, t_release = arm_times(t_catch, config)
    if q_catch is None:
        X = forward_kinematics(q_start)
        return CatchPlan(
            TaskPlan(t_catch, X, X, None, t_release),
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
            knots.append((t_release, np.asarray(q_drop), rest))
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
    task = TaskPlan(t_catch, forward_kinematics(q_catch), X_drop, None, t_release)
    plan = CatchPlan(task, joints, shortfall, joint_cubic=cubic)
    plan.shoulder_excess_deg = shoulder_excess
    return plan


def _plan_pose(
    q_start, t0, x_start, t_catch, X_catch, x_drop, config, ik, dt, limits, xdot0
) -> CatchPlan:
    """The task-space plan to one catch pose, or to the nearest reachable one when it is out of
    reach."""
    task = plan_task_path(t0, x_start, t_catch, X_catch, x_drop, config, xdot0)
    joints = track_task_path(task, q_start, t0, task.t_release, dt, ik, limits)
    if joints.success or (joints.failed_at is not None and joints.failed_at > t_catch):
        return CatchPlan(task, joints, 0.0)
    seeds = ([joints.q[-1]] if len(joints.q) else []) + [np.asarray(q_start)]
    X_reach, shortfall = nearest_reachable_pose(X_catch, seeds, ik, limits)
    if X_reach is None:
        return CatchPlan(task, joints, math.inf)
    task = plan_task_path(t0, x_start, t_catch, X_reach, x_drop, config, xdot0)
    joints = track_task_path(task, q_start, t0, task.t_release, dt, ik, limits)
    return CatchPlan(task, joints, shortfall)
