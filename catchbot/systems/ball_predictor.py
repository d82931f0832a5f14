"""Ball sensing and prediction: what the vision system sees, and where the ball will be caught."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from catchbot.ballistics import CATCH_PLANE_Y, FLOOR_Z, GRAVITY, BallFlightError, plane_crossing
from catchbot.contract import NO_CATCH, NoCatch
from catchbot.prediction import PredictedCatch, PredictedPath


class BallSensor(LeafSystem):
    """The ball's position and velocity as a vision system would report them.

    Input ``ball_state``: the plant's state of the free ball body, [quat (4), p_WBall (3),
    w_WBall (3), v_WBall (3)]. Output ``measurement``: [p_WBall (3), v_WBall (3)] (m, m/s).
    Exact and continuous for now; the place for noise and a sensor rate.

    ``velocity_offset`` (m/s, W) is added to the velocity: a discrete plant's velocity state is
    the mean over the last step, and g h / 2 (``diagram.half_step_velocity``) turns it into the
    velocity at the sample time in free flight."""

    def __init__(self, velocity_offset=(0.0, 0.0, 0.0)):
        super().__init__()
        self._offset = np.asarray(velocity_offset, dtype=float)
        self._state = self.DeclareVectorInputPort("ball_state", 13)
        self.DeclareVectorOutputPort("measurement", 6, self._calc)

    def _calc(self, context, output):
        x = self._state.Eval(context)
        output.SetFromVector(np.concatenate([x[4:7], x[10:13] + self._offset]))


class BallPredictor(LeafSystem):
    """Predicts the catch from a measurement of the ball (thesis section 5.2.2): the ballistic
    path (g, no drag) crossing the catch plane y_W = plane_y.

    Input ``measurement``: [p_WBall, v_WBall] (m, m/s). Output ``catch`` (abstract): the
    PredictedCatch (catchbot.prediction; t in simulation time), or NoCatch (and why) when the
    ball does not reach the plane. As in the thesis the ball is measured once, at the start (an
    initialization event); with ``period`` > 0 it is measured again every period seconds and
    the catch updated."""

    def __init__(
        self,
        plane_y: float = CATCH_PLANE_Y,
        gravity: float = GRAVITY,
        floor_z: float = FLOOR_Z,
        period: float = 0.0,
    ):
        super().__init__()
        self._plane_y, self._g, self._floor_z = plane_y, gravity, floor_z
        self._measurement = self.DeclareVectorInputPort("measurement", 6)
        self._catch = self.DeclareAbstractState(AbstractValue.Make(NO_CATCH))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        if period > 0.0:
            self.DeclarePeriodicUnrestrictedUpdateEvent(period, period, self._update)
        self.DeclareStateOutputPort("catch", self._catch)

    def error(self, context) -> str | None:
        """Why the last prediction gave no catch (None when it gave one)."""
        catch = context.get_abstract_state(self._catch).get_value()
        return catch.reason if isinstance(catch, NoCatch) else None

    def predict(self, t: float, measurement: np.ndarray) -> PredictedCatch | NoCatch:
        """The catch for a measurement taken at time t, or NoCatch and why not."""
        try:
            c = plane_crossing(
                measurement[:3], measurement[3:], self._plane_y, self._g, self._floor_z
            )
        except BallFlightError as e:
            return NoCatch(str(e))
        return PredictedCatch(
            t + c.time,
            c.p_WBall,
            c.v_WBall,
            made_at=t,
            path=PredictedPath(t, np.asarray(measurement[:6], dtype=float), 0.0, self._g),
        )

    def _update(self, context, state):
        catch = self.predict(context.get_time(), self._measurement.Eval(context))
        state.get_mutable_abstract_state(self._catch).set_value(catch)
        return EventStatus.Succeeded()


__all__ = ["BallPredictor", "BallSensor"]
