"""The value a ball predictor hands the planner: where and when the ball will cross the catch
plane, from what, and how sure it is."""

from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass(frozen=True, eq=False)
class PredictedCatch:
    """The ball's predicted crossing of the catch plane: at time t (s, simulation time), at
    p_W (m, W), moving at v_W (m/s). made_at (s): when it was made (the predictor's update;
    a camera's measurement is older by its latency). sigma_m (m): the standard deviation of
    the point in the plane (the larger of its two directions'; 0 for an exact measurement).
    estimate: the filter's belief it was predicted from (catchbot.estimation.BallEstimate:
    the ball's mean state and covariance at the time of the last measurement, so the whole
    predicted path and its uncertainty), None for an exact measurement.

    On the abstract ``catch`` ports (BallPredictor, BallFilter -> CatchTrajectorySource); None
    there means no catch is predicted."""

    t: float
    p_W: np.ndarray
    v_W: np.ndarray
    made_at: float = 0.0
    sigma_m: float = 0.0
    estimate: object = None

    def __post_init__(self):
        object.__setattr__(self, "p_W", np.array(self.p_W, dtype=float).reshape(3))
        object.__setattr__(self, "v_W", np.array(self.v_W, dtype=float).reshape(3))
        self.p_W.setflags(write=False)
        self.v_W.setflags(write=False)

    def __eq__(self, other) -> bool:
        return (isinstance(other, PredictedCatch) and self.t == other.t
                and self.made_at == other.made_at and self.sigma_m == other.sigma_m
                and np.array_equal(self.p_W, other.p_W) and np.array_equal(self.v_W, other.v_W))

    def __hash__(self):
        return hash((self.t, self.made_at, self.sigma_m, self.p_W.tobytes()))

    def __deepcopy__(self, memo):
        return self  # immutable: Drake's state copies may share it

    def moved_from(self, other: PredictedCatch) -> float:
        """m between this catch point and other's."""
        return float(np.linalg.norm(self.p_W - other.p_W))


__all__ = ["PredictedCatch"]
