"""The value a ball predictor hands the planner: where and when the ball will cross the catch
plane, from what, and how sure it is."""

from __future__ import annotations

import dataclasses

import numpy as np

from catchbot.ballistics import GRAVITY
from catchbot.estimation import rk4_step
from catchbot.yaw import turn_points, turn_vectors


@dataclasses.dataclass(frozen=True, eq=False)
class PredictedPath:
    """The ball's predicted mean path: the state x0 = [p (3) m, v (3) m/s] in W at t0 (s),
    flying under gravity g and quadratic drag k |v| v (k 1/m; 0: a vacuum), as the filter's
    model (catchbot.estimation.FlightModel) has it."""

    t0: float
    x0: np.ndarray
    k: float = 0.0
    g: float = GRAVITY

    def __deepcopy__(self, memo):
        return self

    def states(self, times, step: float = 1e-2) -> tuple[np.ndarray, np.ndarray]:
        """(positions (N, 3), velocities (N, 3)) at the times (s, each >= t0): the parabola
        in closed form without drag, RK4 steps of at most `step` s with it."""
        times = np.asarray(times, dtype=float)
        x0 = np.asarray(self.x0, dtype=float)
        if self.k == 0.0:
            tau = (times - self.t0)[:, None]
            a = np.array([0.0, 0.0, -self.g])
            return x0[:3] + x0[3:] * tau + 0.5 * a * tau**2, x0[3:] + a * tau

        order = np.argsort(times)
        out = np.empty((len(times), 6))
        t, y = self.t0, [float(a) for a in x0]
        for i in order:
            while times[i] - t > 1e-12:
                h = min(step, times[i] - t)
                y, t = rk4_step(y, h, self.k, self.g), t + h
            out[i] = y
        return out[:, :3], out[:, 3:]

    def turned(self, yaw: float, axis_x: float) -> PredictedPath:
        """The path as a frame turned by yaw (rad) about the vertical axis through (axis_x, 0)
        sees it: turned by -yaw (gravity is along the axis, drag the same in every direction)."""
        p = turn_points(self.x0[:3], -yaw, axis_x)
        v = turn_vectors(self.x0[3:], -yaw)
        return dataclasses.replace(self, x0=np.concatenate([p, v]))


@dataclasses.dataclass(frozen=True, eq=False)
class PredictedCatch:
    """The ball's predicted crossing of the catch plane: at time t (s, simulation time), at
    p_W (m, W), moving at v_W (m/s). made_at (s): when it was made (the predictor's update;
    a camera's measurement is older by its latency). sigma_m (m): the standard deviation of
    the point in the plane (the larger of its two directions'; 0 for an exact measurement).
    estimate: the filter's belief it was predicted from (catchbot.estimation.BallEstimate:
    the ball's mean state and covariance at the time of the last measurement, so the whole
    predicted path and its uncertainty), None for an exact measurement. path: the mean path the
    point lies on (PredictedPath), so that a planner may catch elsewhere on it.

    On the abstract ``catch`` ports (BallPredictor, BallFilter -> CatchTrajectorySource); None
    there means no catch is predicted."""

    t: float
    p_W: np.ndarray
    v_W: np.ndarray
    made_at: float = 0.0
    sigma_m: float = 0.0
    estimate: object = None
    path: PredictedPath | None = None  # the mean path the catch lies on

    def __post_init__(self):
        object.__setattr__(self, "p_W", np.array(self.p_W, dtype=float).reshape(3))
        object.__setattr__(self, "v_W", np.array(self.v_W, dtype=float).reshape(3))
        self.p_W.setflags(write=False)
        self.v_W.setflags(write=False)

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, PredictedCatch)
            and self.t == other.t
            and self.made_at == other.made_at
            and self.sigma_m == other.sigma_m
            and np.array_equal(self.p_W, other.p_W)
            and np.array_equal(self.v_W, other.v_W)
        )

    def __deepcopy__(self, memo):
        return self  # immutable: Drake's state copies may share it

    @staticmethod
    def from_crossing(crossing, t0: float = 0.0) -> PredictedCatch:
        """The exact catch of a ballistics.PlaneCrossing predicted at t0 (s): at t0 +
        crossing.time, where and how fast the ball crosses."""
        return PredictedCatch(t0 + crossing.time, crossing.p_WBall, crossing.v_WBall, made_at=t0)

    def moved_from(self, other: PredictedCatch) -> float:
        """m between this catch point and other's."""
        return float(np.linalg.norm(self.p_W - other.p_W))

    def turned(self, yaw: float, axis_x: float) -> PredictedCatch:
        """The catch as the trunk turned by yaw (rad) about the waist's axis at (axis_x, 0) sees
        it (catchbot.planning.waist): its point, velocity and path turned by -yaw. The
        filter's estimate (in W) is dropped."""
        if yaw == 0.0:
            return self
        return dataclasses.replace(
            self,
            p_W=turn_points(self.p_W, -yaw, axis_x),
            v_W=turn_vectors(self.v_W, -yaw),
            estimate=None,
            path=None if self.path is None else self.path.turned(yaw, axis_x),
        )

    def at(self, t: float) -> PredictedCatch:
        """The same prediction with its catch moved along its path to time t (s)."""
        p, v = self.path.states([t])
        return dataclasses.replace(self, t=float(t), p_W=p[0], v_W=v[0])


__all__ = ["PredictedCatch", "PredictedPath"]
