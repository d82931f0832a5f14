"""The ball filters (catchbot.estimation) against the flights they model and on recorded noisy
flights (seeded) against the true state."""

import numpy as np
import pytest

from catchbot.ballistics import ballistic_state, thesis_throw
from catchbot.contact import BALL_RADIUS
from catchbot.drag import DragConfig, drag_flight
from catchbot.estimation import (
    BallEstimate,
    FlightModel,
    noisy_flight,
    predict,
    predicted_crossing,
    track,
)

MASS = 0.12
AIR = DragConfig(enabled=True)
DRAG = FlightModel(k=AIR.k(MASS, BALL_RADIUS))
VACUUM = FlightModel(k=0.0)


def test_the_prediction_is_the_model_flight():
    p0, v0 = thesis_throw(0.2, 0.14)
    start = BallEstimate(0.0, np.concatenate([p0, v0]), np.eye(6) * 1e-6)
    p, v = ballistic_state(p0, v0, 0.5)
    np.testing.assert_allclose(predict(start, 0.5, VACUUM).x, np.concatenate([p, v]), atol=1e-10)
    (p_d,), (v_d,) = drag_flight(p0, v0, [0.5], MASS, BALL_RADIUS, AIR)
    np.testing.assert_allclose(predict(start, 0.5, DRAG).x, np.concatenate([p_d, v_d]), atol=1e-8)
    # The covariance grows, and stays symmetric.
    P = predict(start, 0.5, DRAG).P
    assert np.all(np.diag(P) > np.diag(start.P)) and np.allclose(P, P.T)


def _noisy_flight(seed, sigma=0.005, rate=100.0, lead=0.3):
    """The drag flight of the thesis's throw, measured at `rate` Hz with Gaussian noise until
    `lead` s before it crosses the catch plane; and the true crossing."""
    p0, v0 = thesis_throw(0.2, 0.14)
    return noisy_flight(p0, v0, MASS, BALL_RADIUS, AIR, seed, sigma, rate, lead)


def test_the_drag_filter_predicts_the_catch_point_to_centimetre_fractions_and_knows_its_error():
    """5 mm noise at 100 Hz, 0.3 s before the catch: over 20 seeds the filter with drag
    predicts the crossing within 10 mm for 95 % of them (the issue's target; measured 8.2 mm,
    median 4.6) and its covariance is honest (the mean normalised estimation error squared,
    NEES, of the 6-D state near 6; measured 4.8); the same filter without drag misses by about
    twice as much (median 8.9 mm): the drag is what it buys."""
    errors = {"drag": [], "vacuum": []}
    nees = []
    for seed in range(20):
        times, z, truth, v_truth, t_cross, p_cross = _noisy_flight(seed)
        for name, model in (("drag", DRAG), ("vacuum", VACUUM)):
            last = track(times, z, 0.005, model)[-1]
            _, p, _ = predicted_crossing(last, model, 0.35)
            errors[name].append(np.linalg.norm(p - p_cross))
            if name == "drag":
                e = last.x - np.concatenate([truth[-1], v_truth[-1]])
                nees.append(e @ np.linalg.solve(last.P, e))
    drag, vacuum = np.array(errors["drag"]), np.array(errors["vacuum"])
    assert np.percentile(drag, 95) < 0.010, drag
    assert np.median(vacuum) > 1.5 * np.median(drag), (vacuum, drag)
    assert 3.0 < np.mean(nees) < 12.0, nees


def test_the_same_seed_gives_the_same_estimate_and_two_seeds_differ():
    a = track(*_noisy_flight(3)[:2], 0.005, DRAG)[-1].x
    b = track(*_noisy_flight(3)[:2], 0.005, DRAG)[-1].x
    c = track(*_noisy_flight(4)[:2], 0.005, DRAG)[-1].x
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_a_filter_needs_two_measurements_and_cannot_predict_backwards():
    with pytest.raises(ValueError, match="two measurements"):
        track([0.0], [[0, 0, 0]], 0.005, DRAG)
    est = BallEstimate(1.0, np.zeros(6), np.eye(6))
    with pytest.raises(ValueError, match="backwards"):
        predict(est, 0.5, DRAG)
