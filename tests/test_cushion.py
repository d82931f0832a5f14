"""The cushioning catch (catchbot.planning.cushion_motion): the palm meets the ball moving with
it and brakes over a stroke. Checked against forward kinematics (an independent truth of where
the palm goes), with the cushion off as the negative control."""

import dataclasses

import numpy as np
import pytest

from catchbot.ballistics import plane_crossing, thesis_throw
from catchbot.kinematics import (
    HUMAN_JOINT_LIMITS,
    Q_HOME,
    R_W_T,
    forward_kinematics,
    geometric_jacobian,
)
from catchbot.metrics import impact_and_rebound
from catchbot.planning import PlanConfig, cushion_motion, plan_catch
from catchbot.prediction import PredictedCatch
from catchbot.scenario import load_scenario

CUSHION = PlanConfig(cushion_speed_fraction=0.3, cushion_stroke_m=0.1, cushion_runup_m=0.05)


def _centre():
    return plane_crossing(*thesis_throw(0.2, 0.14))


def _palm_W(q):
    return R_W_T @ forward_kinematics(np.asarray(q).ravel())[:3, 3]


def test_the_palm_meets_the_ball_moving_with_it_and_brakes_over_the_stroke():
    c = _centre()
    plain = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        PlanConfig(),
        limits=HUMAN_JOINT_LIMITS,
    )
    plan = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        CUSHION,
        limits=HUMAN_JOINT_LIMITS,
    )
    assert plain.success and plan.success
    q = plan.trajectory()
    q_catch = q.value(c.time).ravel()
    # The catch itself is the plain plan's: the palm on the ball's path, at the catch time.
    np.testing.assert_allclose(_palm_W(q_catch), c.p_WBall, atol=2.5e-4)
    # At the catch the palm moves along the ball at about the fraction of its speed (the
    # least-squares solve trades a little speed for little turning), and hardly turns.
    J = geometric_jacobian(q_catch)
    qdot = q.EvalDerivative(c.time, 1).ravel()
    v_palm = R_W_T @ (J[3:] @ qdot)
    v_ball = np.asarray(c.v_WBall)
    speed = np.linalg.norm(v_ball)
    along = v_palm @ v_ball / speed
    assert 0.8 * 0.3 * speed <= along <= 0.3 * speed + 1e-9
    assert np.linalg.norm(v_palm - along * v_ball / speed) < 0.1 * along
    assert np.linalg.norm(J[:3] @ qdot) < 1.5  # rad/s
    # Then it comes to rest, having given about the stroke along the ball's path (joint space
    # is not straight: within 2 cm); then the hold and the drop as before.
    cushion = cushion_motion(q_catch, c.v_WBall, CUSHION, HUMAN_JOINT_LIMITS)
    t_stop = c.time + cushion.duration
    np.testing.assert_allclose(q.EvalDerivative(t_stop, 1).ravel(), 0.0, atol=1e-9)
    given = _palm_W(q.value(t_stop)) - c.p_WBall
    assert given @ v_ball / speed == pytest.approx(0.1, abs=0.02)
    # It got up to speed from rest over the run-up, behind the catch point on the ball's path.
    t_run = c.time - cushion.runup
    assert cushion.runup > 0.0
    np.testing.assert_allclose(q.EvalDerivative(t_run, 1).ravel(), 0.0, atol=1e-9)
    behind = c.p_WBall - _palm_W(q.value(t_run))
    assert behind @ v_ball / speed == pytest.approx(0.05, abs=0.02)
    assert all(HUMAN_JOINT_LIMITS.contains(qi, 1e-9) for qi in plan.joints.q)
    np.testing.assert_allclose(
        q.value(plan.task.t_drop), plain.trajectory().value(plain.task.t_drop), atol=1e-9
    )
    # Negative control: the plain plan is at rest at the catch.
    np.testing.assert_allclose(plain.trajectory().EvalDerivative(c.time, 1).ravel(), 0.0, atol=1e-9)


def test_no_cushion_where_the_joint_ranges_leave_no_room():
    c = _centre()
    q_catch = (
        plan_catch(
            Q_HOME,
            0.0,
            PredictedCatch.from_crossing(c),
            PlanConfig(),
            limits=HUMAN_JOINT_LIMITS,
        )
        .trajectory()
        .value(c.time)
        .ravel()
    )
    free = cushion_motion(q_catch, c.v_WBall, CUSHION, HUMAN_JOINT_LIMITS)
    assert free.duration > 0.0
    # Ranges that end at the catch configuration in the direction the stroke would go.
    step = free.q_stop - q_catch
    upper = np.where(step > 0, q_catch, np.asarray(HUMAN_JOINT_LIMITS.upper))
    lower = np.where(step < 0, q_catch, np.asarray(HUMAN_JOINT_LIMITS.lower))
    tight = dataclasses.replace(HUMAN_JOINT_LIMITS, lower=tuple(lower), upper=tuple(upper))
    assert cushion_motion(q_catch, c.v_WBall, CUSHION, tight).duration == 0.0
    assert cushion_motion(q_catch, c.v_WBall, PlanConfig(), HUMAN_JOINT_LIMITS).duration == 0.0


def test_a_cushion_needs_the_joint_space_plan():
    with pytest.raises(ValueError, match="path_space 'joint'"):
        load_scenario("Thesis", overrides="{plan: {cushion_speed_fraction: 0.3}}")
    with pytest.raises(ValueError, match=r"cushion_speed_fraction must be in \[0, 0.9\]"):
        load_scenario("Defaults", overrides="{plan: {cushion_speed_fraction: 1.2}}")


def test_impact_speed_and_rebound_from_the_ball_in_the_palm_frame():
    """A ball falling onto the palm at 4 m/s along -z_P, squashing 3 mm and bouncing 12 mm."""
    t = np.arange(0.0, 0.2, 1e-3)
    z = np.where(t < 0.1, 0.4 - 4.0 * t, 0.0)
    z[(t >= 0.1) & (t < 0.103)] = -0.003
    z[(t >= 0.103) & (t < 0.13)] = 0.012
    p_P = np.column_stack([np.zeros_like(t), np.zeros_like(t), z])
    speed, rebound = impact_and_rebound(t, p_P, 0.1)
    assert speed == pytest.approx(4.0)
    assert rebound == pytest.approx(0.015)
    assert impact_and_rebound(t, p_P, None) == (None, None)


def test_a_cushioned_catch_meets_the_ball_slower_and_it_bounces_less(centre_catch):
    """End to end at the grid's centre: the Cushion scenario's palm moves with the ball, so the
    ball meets it slower and rebounds less than the defaults' palm at rest; it is caught."""
    from catchbot.experiment import Throw, run_catch

    cushioned = run_catch(load_scenario("Cushion"), Throw.at_target(0.2, 0.14)).result
    plain = centre_catch.result
    assert cushioned.verdict == plain.verdict == "caught"
    # The defaults' palm meets the ball at about its speed on the plane (the parabola's 5.2 m/s;
    # measured 5.6: the palm still closes in at the end of its reach, the PD's lag); the
    # cushion's palm takes up some 0.3 of it (the scenario's 0.35, less what the joint-space
    # solve gives up for little turning and the arm's lag).
    arriving = float(np.linalg.norm(_centre().v_WBall))
    assert arriving <= plain.impact_speed_m_s <= arriving + 0.5
    assert cushioned.impact_speed_m_s < 0.8 * plain.impact_speed_m_s
    assert cushioned.rebound_mm < plain.rebound_mm


def test_a_cupped_hand_waits_partly_closed(centre_catch):
    """The defaults' digits stand about 0.3 of the way closed (the measured closure of the
    least closed digit) just before the hand closes; FlatHand's are flat (the negative
    control). Both catch the centre throw."""
    from catchbot.experiment import Throw, run_catch

    scenario = load_scenario("FlatHand")
    flat = run_catch(scenario, Throw.at_target(0.2, 0.14))
    assert flat.result.verdict == "caught"
    for run, expected in ((centre_catch, 0.3), (flat, 0.0)):
        close = scenario.phases(run.result.catch_time_s).close
        i = int(np.searchsorted(run.t, close)) - 2
        assert run.digit_closure[i] == pytest.approx(expected, abs=0.05)


def test_the_catcher_meets_the_ball_slower_bounces_less_and_tracks_closer():
    """The Catcher scenario (feedforward, cushion, the defaults' cupped hand) at the grid's
    centre, against FlatHand (the thesis's PD, a palm at rest, a flat hand): caught, the ball
    meeting the palm slower, rebounding less, the palm far nearer its plan."""
    from catchbot.experiment import Throw, run_catch

    catcher = run_catch(load_scenario("Catcher"), Throw.at_target(0.2, 0.14)).result
    flat_pd_alone = load_scenario("FlatHand", overrides="{arm_feedforward: false}")
    plain = run_catch(flat_pd_alone, Throw.at_target(0.2, 0.14)).result
    assert catcher.verdict == "caught"
    assert catcher.impact_speed_m_s < 0.8 * plain.impact_speed_m_s
    assert catcher.rebound_mm < 0.8 * plain.rebound_mm
    assert catcher.mean_position_error_mm < 0.5 * plain.mean_position_error_mm
