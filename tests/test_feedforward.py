"""The arm's feedforward (catchbot.systems.ArmFeedforward): the planned motion's inverse
dynamics added to the PD. Its output against catchbot.dynamics, and its effect end to end."""

import numpy as np

from catchbot.arm_model import load_hand
from catchbot.ballistics import plane_crossing, thesis_throw
from catchbot.contract import NO_CATCH, NO_PLAN, PlanRecord
from catchbot.dynamics import shared_arm_dynamics
from catchbot.kinematics import HUMAN_JOINT_LIMITS, JOINT_NAMES, Q_HOME
from catchbot.planning import PlanConfig, plan_catch
from catchbot.prediction import PredictedCatch
from catchbot.scenario import load_scenario
from catchbot.systems import ArmFeedforward

ACTUATORS = ["index_proximal", *reversed(JOINT_NAMES), "thumb_proximal"]  # any order


def _output(system, context):
    return system.GetOutputPort("actuation").Eval(context)


def test_feedforward_is_the_plans_inverse_dynamics_in_actuator_order():
    system = ArmFeedforward(Q_HOME, ACTUATORS)
    context = system.CreateDefaultContext()
    dynamics = shared_arm_dynamics()
    arm = [ACTUATORS.index(n) for n in JOINT_NAMES]
    # No plan: the gravity torque of the start pose; nothing for the digits.
    system.GetInputPort("plan").FixValue(context, NO_PLAN)
    tau = _output(system, context)
    np.testing.assert_allclose(tau[arm], dynamics.torques(Q_HOME, np.zeros(6), np.zeros(6))[0])
    assert tau[0] == tau[-1] == 0.0
    # A plan: its q, q' and q'' at the context's time.
    c = plane_crossing(*thesis_throw(0.2, 0.14))
    plan = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        PlanConfig(),
        limits=HUMAN_JOINT_LIMITS,
    )
    q_of_t = plan.trajectory()
    system.GetInputPort("plan").FixValue(context, PlanRecord(NO_CATCH, NO_CATCH, plan, 0.0, q_of_t))
    context.SetTime(0.3)
    expected = dynamics.torques(
        q_of_t.value(0.3).ravel(),
        q_of_t.EvalDerivative(0.3, 1).ravel(),
        q_of_t.EvalDerivative(0.3, 2).ravel(),
    )[0]
    np.testing.assert_allclose(_output(system, context)[arm], expected)
    # The motion's own torques differ from holding still (negative control).
    assert (
        np.abs(
            expected - dynamics.torques(q_of_t.value(0.3).ravel(), np.zeros(6), np.zeros(6))[0]
        ).max()
        > 0.5
    )


def test_the_digits_feedforward_is_theirs_and_the_arms_can_be_left_out():
    """With digits, their entries are torques_with_digits' (in actuator order); with arm=False
    the arm's entries are zero and the digits' the same."""
    hand = [d.joint for d in load_hand()]
    actuators = [*reversed(hand[:3]), *JOINT_NAMES, *hand[3:]]  # any order
    c = plane_crossing(*thesis_throw(0.2, 0.14))
    plan = plan_catch(
        Q_HOME, 0.0, PredictedCatch.from_crossing(c), PlanConfig(), limits=HUMAN_JOINT_LIMITS
    )
    q_of_t = plan.trajectory()
    record = PlanRecord(NO_CATCH, NO_CATCH, plan, 0.0, q_of_t)
    arm, each = shared_arm_dynamics().torques_with_digits(
        *(q_of_t.EvalDerivative(0.3, k).ravel() for k in (0, 1, 2))
    )
    outputs = []
    for arm_on in (True, False):
        system = ArmFeedforward(Q_HOME, actuators, hand, arm=arm_on)
        context = system.CreateDefaultContext()
        system.GetInputPort("plan").FixValue(context, record)
        context.SetTime(0.3)
        outputs.append(_output(system, context))
    for tau in outputs:
        np.testing.assert_array_equal([tau[actuators.index(n)] for n in hand], each[0])
    assert np.abs(each[0]).max() > 0.01  # N m: the reach loads the digits
    arm_rows = [actuators.index(n) for n in JOINT_NAMES]
    np.testing.assert_allclose(outputs[0][arm_rows], arm[0])
    assert not outputs[1][arm_rows].any()


def test_with_feedforward_the_pd_tracks_the_plan_far_closer(centre_catch):
    """The defaults (the feedforward on) against the thesis's PD alone at the grid's centre."""
    from catchbot.experiment import Throw, run_catch

    assert load_scenario().arm_feedforward and not load_scenario("Thesis").arm_feedforward
    scenario = load_scenario(overrides="{arm_feedforward: false}")
    plain = run_catch(scenario, Throw.at_target(0.2, 0.14)).result
    result = centre_catch.result
    assert result.verdict == plain.verdict == "caught"
    assert result.mean_position_error_mm < 0.5 * plain.mean_position_error_mm
    assert result.max_position_error_mm < plain.max_position_error_mm


def test_the_digits_are_held_only_for_a_ball_near_the_palms_normal():
    """hand_feedforward_max_slant_deg: the digits' entries are torques_with_digits' for a catch
    whose ball comes in along the palm's normal (the thesis's throw, the palm facing it), and
    zero for the same plan's ball 45 deg off it (the arm's entries the same); with 180 deg (the
    default) they are held for both (the negative control)."""
    from catchbot.kinematics import R_W_T

    hand = [d.joint for d in load_hand()]
    actuators = [*JOINT_NAMES, *hand]
    c = plane_crossing(*thesis_throw(0.2, 0.14))
    head_on = PredictedCatch.from_crossing(c)
    plan = plan_catch(Q_HOME, 0.0, head_on, PlanConfig(), limits=HUMAN_JOINT_LIMITS)
    q_of_t = plan.trajectory()
    R_WP = R_W_T @ plan.task.X_TP_catch[:3, :3]
    speed = float(np.linalg.norm(head_on.v_W))
    slanted_v = R_WP @ (speed * np.array([np.sin(np.pi / 4), 0.0, -np.cos(np.pi / 4)]))
    slanted = PredictedCatch(head_on.t, head_on.p_W, slanted_v)
    _, each = shared_arm_dynamics().torques_with_digits(
        *(q_of_t.EvalDerivative(0.3, k).ravel() for k in (0, 1, 2))
    )
    digit_rows = [actuators.index(n) for n in hand]

    def digits(max_slant, catch):
        system = ArmFeedforward(Q_HOME, actuators, hand, max_slant_deg=max_slant)
        context = system.CreateDefaultContext()
        record = PlanRecord(catch, catch, plan, 0.0, q_of_t)
        system.GetInputPort("plan").FixValue(context, record)
        context.SetTime(0.3)
        return _output(system, context)[digit_rows]

    np.testing.assert_array_equal(digits(15.0, head_on), each[0])
    assert np.abs(each[0]).max() > 0.01
    assert not digits(15.0, slanted).any()
    np.testing.assert_array_equal(digits(180.0, slanted), each[0])
