"""The arm's clearance to the ball (catchbot.clearance) against the capsule's analytic distance,
and the verdict rules that read what touched the ball."""

import numpy as np
import pytest

from catchbot import metrics
from catchbot.clearance import ArmClearance, ballistic_path_before
from catchbot.kinematics import Q_HOME

BALL_RADIUS = 0.025
FOREARM = {"radius": 0.03, "length": 0.135, "z": 0.0775}  # sdf/catchbot_arm.sdf, forearm_link


@pytest.fixture(scope="module")
def clearance():
    return ArmClearance()


def _forearm_axis(clearance):
    """The forearm capsule's segment in W at home, from the plant's pose of its link."""
    plant, context = clearance._plant, clearance._plant_context
    for joint, q in zip(clearance._joints, Q_HOME):
        joint.set_angle(context, q)
    X = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName("forearm_link"))
    half = FOREARM["length"] / 2
    return (
        X.multiply([0.0, 0.0, FOREARM["z"] - half]),
        X.multiply([0.0, 0.0, FOREARM["z"] + half]),
    )


@pytest.mark.parametrize("offset", [0.2, 0.08, 0.04, 0.0])
def test_the_distance_to_the_forearm_is_the_capsules(clearance, offset):
    """The ball beside the middle of the forearm at home (nothing else is as near): the
    distance is the capsule's, |offset| - r_capsule - r_ball, negative when they overlap."""
    a, b = _forearm_axis(clearance)
    middle = (a + b) / 2
    axis = (b - a) / np.linalg.norm(b - a)
    side = np.cross(axis, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    p = middle + offset * side
    expected = offset - FOREARM["radius"] - BALL_RADIUS
    assert clearance.distance(Q_HOME, p) == pytest.approx(expected, abs=1e-6)


def test_the_hand_does_not_count(clearance):
    """A ball resting on the palm at home is near the hand, not the arm's links."""
    from catchbot.kinematics import R_W_T, forward_kinematics

    p_rest = R_W_T @ forward_kinematics(Q_HOME)[:3, 3]
    assert clearance.distance(Q_HOME, p_rest) > 0.05


def test_the_path_before_the_catch_is_the_ballistic_one():
    """Thrown from the first point with the velocity it had there, the ball passes the others
    (catchbot.ballistics, forward in time)."""
    from catchbot.ballistics import GRAVITY, ballistic_state

    p, v = np.array([0.2, 0.35, 0.14]), np.array([0.0, -3.7, -3.6])
    tau = np.array([-0.2, -0.1, 0.0])
    points = ballistic_path_before(p, v, tau)
    v_then = v + np.array([0.0, 0.0, GRAVITY * 0.2])
    for dt, point in zip(tau + 0.2, points):
        np.testing.assert_allclose(ballistic_state(points[0], v_then, dt)[0], point, atol=1e-12)


def test_what_touched_first_and_when_the_arm_did():
    names = ["palm", "index", "middle", "ring", "little", "thumb", "arm", "other"]
    t = np.arange(5) * 1e-3
    contacts = np.zeros((5, 8))
    contacts[2, 6] = 1.0  # the arm at 2 ms
    contacts[3, 0] = 1.0  # then the palm
    assert metrics.first_touches(t, contacts, names) == ("arm", pytest.approx(2e-3))
    contacts[2, 0] = 1.0  # the palm at the same sample as the arm: the hand's
    assert metrics.first_touches(t, contacts, names)[0] == "palm"
    assert metrics.first_touches(t, np.zeros((5, 8)), names) == (None, None)


def test_a_ball_the_arm_meets_before_the_hand_is_hit_arm_whatever_follows():
    held = metrics.HoldAnalysis(impact_time=0.5, first_held=0.51, held_until=2.0)
    assert metrics.verdict(True, held, 1.9, True, 1e-3) == "caught"
    assert metrics.verdict(True, held, 1.9, True, 1e-3, arm_touch_time=0.49) == "hit_arm"
    # The arm brushed after the hand met the ball: still the hand's catch.
    assert metrics.verdict(True, held, 1.9, True, 1e-3, arm_touch_time=0.505) == "caught"
    never = metrics.HoldAnalysis(impact_time=None, first_held=None, held_until=None)
    assert metrics.verdict(True, never, 1.9, False, 1e-3, arm_touch_time=0.4) == "hit_arm"
    assert metrics.verdict(False, never, 1.9, False, 1e-3, arm_touch_time=0.4) == "unreachable"
