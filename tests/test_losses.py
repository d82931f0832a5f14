"""Why a reached throw was lost (catchbot.losses): each cause from the measures that define
it, the order they are tested in, and the arrival's measures against series whose answers are
known (a palm standing off its catch point, a ball arriving along and across the normal)."""

import math

import numpy as np
import pytest

from catchbot.losses import (
    BOUNCE_MM,
    CAUSES,
    FACING_DEG,
    LATE_MM,
    SLANT_DEG,
    Arrival,
    arrival,
    loss_cause,
    loss_summary,
)

ON_TIME = Arrival(palm_off_catch_mm=2.0, palm_speed_m_s=0.1, incidence_deg=5.0, closure=0.3)


def _cause(
    verdict="missed", first="palm", at=ON_TIME, shortfall=0.0, rebound=5.0, miss=3.0, held=None
):
    return loss_cause(verdict, first, at, shortfall, rebound, miss, held_s=held)


def test_a_catch_or_a_throw_not_reached_has_no_cause():
    for verdict in ("caught", "unreachable", "invalid_throw"):
        assert _cause(verdict) is None


@pytest.mark.parametrize(
    "kwargs,cause",
    [
        ({"verdict": "hit_arm", "first": "arm"}, "arm"),
        ({"verdict": "dropped"}, "carry"),
        ({"verdict": "dropped", "held": 0.02, "rebound": 40.0}, "bounce"),  # lost at the catch
        ({"verdict": "not_in_bin"}, "release"),
        ({"first": None, "miss": 40.0}, "prediction"),
        ({"at": Arrival(40.0, 1.0, 5.0, 0.3)}, "late"),
        ({"first": None}, "no_touch"),
        ({"first": "index"}, "digits"),
        ({"shortfall": 45.0}, "facing"),
        ({"at": Arrival(2.0, 0.1, 60.0, 0.3)}, "slant"),
        ({"rebound": 40.0}, "bounce"),
        ({}, "grip"),
    ],
)
def test_each_cause_from_the_measure_that_defines_it(kwargs, cause):
    assert cause in CAUSES
    assert _cause(**kwargs) == cause


def test_the_causes_are_tested_in_order_and_at_their_thresholds():
    """A throw late and slanted is late (the reach comes first); just under a threshold is not
    over it (the negative controls)."""
    both = Arrival(LATE_MM + 1.0, 1.0, SLANT_DEG + 10.0, 0.3)
    assert _cause(at=both) == "late"
    assert _cause(at=Arrival(LATE_MM - 1.0, 1.0, SLANT_DEG - 1.0, 0.3)) == "grip"
    assert _cause(shortfall=FACING_DEG - 1.0, rebound=BOUNCE_MM - 1.0) == "grip"
    assert _cause(first="thumb", shortfall=FACING_DEG + 1.0) == "digits"
    assert _cause(verdict="dropped", at=both, held=0.5) == "carry"  # held: lost in the carry
    assert _cause(verdict="dropped", at=both, held=0.05) == "late"


def test_the_arrival_measures_the_palm_and_the_balls_approach():
    t = np.arange(0.0, 0.1, 1e-3)
    p_palm = np.zeros((len(t), 3))
    p_palm[:, 0] = 2.0 * t  # the palm moving along x at 2 m/s
    catch_point = np.array([0.1, 0.0, 0.0])  # where it should be at t = 0.05
    # The ball straight down the palm's normal at 5 m/s, then 30 deg off it.
    for angle in (0.0, 30.0):
        a = math.radians(angle)
        v = 5.0 * np.array([math.sin(a), 0.0, -math.cos(a)])
        p_ball_P = np.array([0.0, 0.0, 0.3]) + t[:, None] * v
        closure = np.linspace(0.0, 1.0, len(t))
        at = arrival(t, p_palm, catch_point, p_ball_P, closure, 0.05, touched=True)
        assert at.palm_off_catch_mm == pytest.approx(0.0, abs=1e-9)
        assert at.palm_speed_m_s == pytest.approx(2.0)
        assert at.incidence_deg == pytest.approx(angle, abs=1e-6)
        assert at.closure == pytest.approx(closure[50])
    late = arrival(t, p_palm, catch_point, p_ball_P, closure, 0.03, touched=False)
    assert late.palm_off_catch_mm == pytest.approx(40.0)  # 20 ms early: 40 mm short
    assert late.incidence_deg is None  # no touch: no incidence
    assert arrival(t, p_palm, None, p_ball_P, closure, None, touched=False) == Arrival(
        None, None, None, None
    )


def test_the_loss_summary_counts_reached_throws_by_speed_and_cause():
    verdicts = ["caught", "dropped", "unreachable", "missed", "caught", "invalid_throw", "hit_arm"]
    causes = ["", "carry", "", "late", None, "", "arm"]
    speeds = [3.2, 3.9, 4.1, 5.5, 5.0, 100.0, 8.9]
    s = loss_summary(verdicts, causes, speeds)
    assert s["reached"] == 5 and s["reached_caught"] == 2
    assert s["reached_catch_rate"] == pytest.approx(0.4)
    assert s["losses_by_cause"] == {"arm": 1, "carry": 1, "late": 1}
    assert list(s["by_speed"]) == ["3-4", "5-6", "8-9"]  # 4.1 and 100 were not reached
    assert s["by_speed"]["3-4"] == {
        "reached": 2,
        "caught": 1,
        "reached_catch_rate": 0.5,
        "losses_by_cause": {"carry": 1},
    }
    assert s["by_speed"]["8-9"]["reached_catch_rate"] == 0.0
    assert loss_summary([], [], [])["reached_catch_rate"] is None  # no NaN in JSON
