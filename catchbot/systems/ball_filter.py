"""The ball's state from a camera's measurements, and the catch it predicts."""

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from catchbot.ballistics import CATCH_PLANE_Y
from catchbot.contract import NO_CATCH, NoCatch, declare_typed_output
from catchbot.estimation import (
    BallEstimate,
    FlightModel,
    initial_estimate,
    predict,
    predicted_crossing,
    update,
)
from catchbot.prediction import PredictedCatch, PredictedPath
from catchbot.systems.camera import MEASUREMENT_SIZE


@dataclasses.dataclass(frozen=True)
class FilterRecord:
    """What the filter has: its belief (None before two measurements), the last measurement
    it used (its time), how many it used, the first one (to start from), its catch (None
    before one is predicted), every catch it has predicted, oldest first, and why its last
    prediction gave none."""

    estimate: BallEstimate | None = None
    last_t: float = -math.inf
    count: int = 0
    first: tuple | None = None
    catch: PredictedCatch | None = None
    history: tuple[PredictedCatch, ...] = ()
    error: str | None = "no measurement yet"  # why there is no catch (None when there is)

    def __deepcopy__(self, memo):
        # Immutable (an update makes a new record): a copy may share it. Drake copies the
        # state at every update, 1,000 times a second; deep copies of the history cost 8 s
        # of a 9 s catch (cProfile).
        return self


class BallFilter(LeafSystem):
    """A Kalman filter (catchbot.estimation; extended, with drag, when the model's k > 0) on
    the camera's measurements, and the catch its believed path predicts.

    Input ``measurement``: [valid, t_taken, p_WBall (3)] (systems.camera). Output ``catch``
    (abstract): the PredictedCatch where the believed mean path crosses the catch plane, with
    the belief and the point's standard deviation in the plane; NoCatch (and why) until
    min_measurements have been used and that deviation is at most max_sigma_m (m). Every
    `period` s it takes
    the newest measurement if it is new: the first two start the belief (position, and
    velocity from their difference), each later one is predicted to and fused, until the
    believed ball is past the plane."""

    def __init__(
        self,
        model: FlightModel,
        noise_m: float,
        period: float,
        min_measurements: int = 5,
        plane_y: float = CATCH_PLANE_Y,
        max_sigma_m: float = math.inf,
    ):
        super().__init__()
        self._model, self._sigma = model, max(noise_m, 1e-4)  # (an exact camera: 0.1 mm)
        self._min, self._plane_y, self._max_sigma = min_measurements, plane_y, max_sigma_m
        self._measurement = self.DeclareVectorInputPort("measurement", MEASUREMENT_SIZE)
        self._record = self.DeclareAbstractState(AbstractValue.Make(FilterRecord()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        declare_typed_output(
            self,
            "catch",
            NO_CATCH,
            self._calc,
            prerequisites_of_calc={self.abstract_state_ticket(self._record)},
        )

    def record(self, context) -> FilterRecord:
        return context.get_abstract_state(self._record).get_value()

    def error(self, context) -> str | None:
        """Why the filter has no catch (None when it has one)."""
        return self.record(context).error

    def _update(self, context, state):
        z = self._measurement.Eval(context)
        record = self.record(context)
        if z[0] < 0.5 or z[1] <= record.last_t:
            return EventStatus.DidNothing()
        if record.estimate is not None and record.estimate.x[1] < self._plane_y:
            return EventStatus.DidNothing()  # the ball is past the plane: nothing to predict
        t, p = float(z[1]), z[2:5].copy()
        if record.first is None:
            new = FilterRecord(None, t, 1, (t, p), error="one measurement so far")
        else:
            if record.estimate is None:
                t0, p0 = record.first
                sigma_v = 2.0 * self._sigma / (t - t0) + 1.0
                est = initial_estimate(t, p, self._sigma, sigma_v, (p - p0) / (t - t0))
            else:
                est = update(predict(record.estimate, t, self._model), p, self._sigma)
            catch, history = record.catch, record.history
            error = f"fewer than {self._min} measurements"
            if record.count + 1 >= self._min:
                catch, error = self._catch(est, context.get_time())
                if catch is not None:
                    history = history + (catch,)
            new = FilterRecord(est, t, record.count + 1, record.first, catch, history, error)
        state.get_mutable_abstract_state(self._record).set_value(new)
        return EventStatus.Succeeded()

    def _catch(self, est: BallEstimate, now: float) -> tuple[PredictedCatch | None, str | None]:
        """(the catch the belief predicts, None), or (None, why there is none)."""
        try:
            t, p, v = predicted_crossing(est, self._model, self._plane_y)
        except ValueError as e:
            return None, str(e)
        sigma = crossing_sigma(est, self._model, t, v)
        if sigma > self._max_sigma:
            return None, (
                f"the predicted catch point's deviation {1e3 * sigma:.0f} mm is over "
                f"{1e3 * self._max_sigma:.0f} mm"
            )
        return PredictedCatch(
            t,
            p,
            v,
            made_at=now,
            sigma_m=sigma,
            estimate=est,
            path=PredictedPath(est.t, est.x, self._model.k, self._model.g),
        ), None

    def _calc(self, context, output):
        record = self.record(context)
        output.set_value(record.catch if record.catch is not None else NoCatch(record.error))


def crossing_sigma(est: BallEstimate, model: FlightModel, t_cross: float, v_cross) -> float:
    """m: the standard deviation (the larger of the plane's two directions') of where the
    believed path crosses the plane y_W = const at about t_cross moving at v_cross: the position
    covariance predicted to t_cross (coarse steps: the covariance is smooth), carried along the
    velocity onto the plane."""
    P = predict(est, max(t_cross, est.t), model, substep=0.02).P[:3, :3]
    v = np.asarray(v_cross, dtype=float)
    M = np.eye(3) - np.outer(v, [0.0, 1.0, 0.0]) / v[1]  # a point's shift along v to the plane
    C = M @ P @ M.T
    return math.sqrt(max(float(np.linalg.eigvalsh(C).max()), 0.0))


__all__ = ["BallFilter", "FilterRecord", "crossing_sigma"]
