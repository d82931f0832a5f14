"""Ball flight against the closed-form parabola."""

import math

import numpy as np
import pytest

from catchbot.ballistics import (
    GRAVITY,
    BallFlightError,
    ballistic_state,
    plane_crossing,
    thesis_throw,
)


@pytest.mark.parametrize("x,h", [(0.0, 0.0), (0.2, 0.14), (0.4, 0.35)])
def test_thesis_throw_crosses_the_plane_at_the_target_at_the_throw_height(x, h):
    p0, v0 = thesis_throw(x, h)
    c = plane_crossing(p0, v0)
    v, e = 5.2, math.radians(45)
    assert c.time == pytest.approx(2 * v * math.sin(e) / GRAVITY, rel=1e-12)  # 0.7496 s
    assert c.time > 0.74  # "just over 0.74 s" (section 6.1)
    np.testing.assert_allclose(c.p_WBall, [x, 0.35, h], atol=1e-12)
    np.testing.assert_allclose(c.v_WBall, [0, -v * math.cos(e), -v * math.sin(e)], atol=1e-12)
    assert p0[1] - 0.35 == pytest.approx(v * v / GRAVITY)  # about 2.76 m in front of it


def test_crossing_is_on_the_parabola():
    rng = np.random.default_rng(0)
    for _ in range(100):
        p0 = np.array([rng.uniform(-1, 1), rng.uniform(1, 4), rng.uniform(-0.5, 0.5)])
        v0 = np.array([rng.uniform(-1, 1), rng.uniform(-8, -2), rng.uniform(0, 5)])
        c = plane_crossing(p0, v0, floor_z=-100.0)
        t = c.time
        expected = p0 + v0 * t + 0.5 * np.array([0, 0, -GRAVITY]) * t * t
        np.testing.assert_allclose(c.p_WBall, expected, atol=1e-12)
        np.testing.assert_allclose(c.v_WBall, v0 + np.array([0, 0, -GRAVITY]) * t, atol=1e-12)
        p, v = ballistic_state(p0, v0, t)
        assert p[1] == pytest.approx(0.35)


def test_bad_throws_are_refused_with_a_reason():
    with pytest.raises(BallFlightError, match="moves away"):
        plane_crossing([0, 3, 0], [0, 1, 1])
    with pytest.raises(BallFlightError, match="lands"):
        plane_crossing([0, 10, 0], [0, -1, 0])
    with pytest.raises(BallFlightError, match="finite"):
        plane_crossing([0, math.nan, 0], [0, -1, 0])
    with pytest.raises(BallFlightError, match="not in front"):
        plane_crossing([0, 0.2, 0], [0, -1, 0])
    with pytest.raises(BallFlightError, match="speed"):
        thesis_throw(0.2, 0.1, speed=-1.0)


@pytest.mark.parametrize(
    "p, v, words",
    [
        ([0, 30, 0], [0, -10, 5], "at most 20 m"),  # starts too far away
        ([0, 3, 0], [0, -31, 0], "at most 30 m/s"),  # too fast
        ([0, 3, 5], [0, -0.5, 25], "at most 5 s"),  # a lob that takes 5.3 s to reach the plane
    ],
)
def test_throws_that_would_ask_for_hours_of_simulation_are_bounded(p, v, words):
    with pytest.raises(BallFlightError, match=words):
        plane_crossing(p, v)
    # ... and just inside each bound the same kind of throw is accepted.
    plane_crossing([0, 3, 0], [0, -29.9, 0])
    plane_crossing([0, 19.9, 0], [0, -29.0, 5])
    plane_crossing([0, 2.7, 5], [0, -0.5, 25])  # 4.7 s
