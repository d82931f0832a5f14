"""The ball's state from a camera's measurements, and the catch it predicts."""

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from catchbot.ballistics import CATCH_PLANE_Y
from catchbot.estimation import (
    BallEstimate,
    FlightModel,
    initial_estimate,
    predict,
    predicted_crossing,
    update,
)
from catchbot.systems.ball_predictor import CATCH_SIZE, catch_vector
from catchbot.systems.camera import MEASUREMENT_SIZE


@dataclasses.dataclass(frozen=True)
class FilterRecord:
    """What the filter has: its belief (None before two measurements), the last measurement
    it used (its time), how many it used, the first one (to start from), and its catch."""

    estimate: BallEstimate | None = None
    last_t: float = -math.inf
    count: int = 0
    first: tuple | None = None
    catch: tuple = tuple(catch_vector(False))
    # (t of the measurement, t_catch, p_WCatch) of every catch predicted so far, oldest first.
    history: tuple = ()


class BallFilter(LeafSystem):
    """A Kalman filter (catchbot.estimation; extended, with drag, when the model's k > 0) on
    the camera's measurements, and the catch its believed path predicts.

    Input ``measurement``: [valid, t_taken, p_WBall (3)] (systems.camera). Output ``catch``:
    [valid, t_catch, p_WCatch (3), v_WCatch (3)], as BallPredictor's: where the believed mean
    path crosses the catch plane, valid once min_measurements have been used. Every `period`
    s it takes the newest measurement if it is new: the first two start the belief (position,
    and velocity from their difference), each later one is predicted to and fused."""

    def __init__(self, model: FlightModel, noise_m: float, period: float,
                 min_measurements: int = 5, plane_y: float = CATCH_PLANE_Y):
        super().__init__()
        self._model, self._sigma = model, max(noise_m, 1e-4)  # (an exact camera: 0.1 mm)
        self._min, self._plane_y = min_measurements, plane_y
        self._measurement = self.DeclareVectorInputPort("measurement", MEASUREMENT_SIZE)
        self._record = self.DeclareAbstractState(AbstractValue.Make(FilterRecord()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort("catch", CATCH_SIZE, self._calc,
                                     prerequisites_of_calc={
                                         self.abstract_state_ticket(self._record)})
        self.last_error: str | None = "no measurement yet"

    def record(self, context) -> FilterRecord:
        return context.get_abstract_state(self._record).get_value()

    def _update(self, context, state):
        z = self._measurement.Eval(context)
        record = self.record(context)
        if z[0] < 0.5 or z[1] <= record.last_t:
            return EventStatus.DidNothing()
        t, p = float(z[1]), z[2:5].copy()
        if record.first is None:
            new = FilterRecord(None, t, 1, (t, p))
        else:
            if record.estimate is None:
                t0, p0 = record.first
                sigma_v = 2.0 * self._sigma / (t - t0) + 1.0
                est = initial_estimate(t, p, self._sigma, sigma_v, (p - p0) / (t - t0))
            else:
                est = update(predict(record.estimate, t, self._model), p, self._sigma)
            catch, history = record.catch, record.history
            if record.count + 1 >= self._min:
                catch = tuple(self._catch(est))
                if catch[0] > 0.5:
                    history = history + ((t, catch[1], np.array(catch[2:5])),)
            new = FilterRecord(est, t, record.count + 1, record.first, catch, history)
        state.get_mutable_abstract_state(self._record).set_value(new)
        return EventStatus.Succeeded()

    def _catch(self, est: BallEstimate) -> np.ndarray:
        try:
            t, p, v = predicted_crossing(est, self._model, self._plane_y)
        except ValueError as e:
            self.last_error = str(e)
            return catch_vector(False)
        self.last_error = None
        return catch_vector(True, t, p, v)

    def _calc(self, context, output):
        output.SetFromVector(np.asarray(self.record(context).catch))


__all__ = ["BallFilter", "FilterRecord"]
