"""A continuous plant under Drake's error-controlled CENIC integrator (the default scenario):
its configuration's checks, the two Drake 1.51.1 faults the diagram works around (sliver steps,
the PD's desired velocity), the bounce it resolves and the catch it makes.

Independent truths: the contact law solved without a time step (catchbot.bounce), and the same
catch on the discrete plant, whose errors are converged to a few per cent at 1 ms
(docs/convergence_grid.md)."""

import numpy as np
import pytest
from helpers import QUICK, run_cli

import catchbot.diagram as diagram_module
from catchbot.bounce import reference_bounce, simulate_bounce
from catchbot.convergence import Study
from catchbot.experiment import Throw, run_catch, simulate_catch
from catchbot.kinematics import JOINT_NAMES
from catchbot.scenario import load_scenario


def test_the_default_is_a_continuous_plant_under_cenic_and_discrete_names_the_old_plant():
    scenario = load_scenario()
    scenario.validate()
    assert scenario.continuous and scenario.plant.time_step == 0.0
    assert scenario.simulator_config.integration_scheme == "cenic"
    assert scenario.sample_period_s == scenario.control_period_s
    assert scenario.integration_label() == "cenic, accuracy 1e-05"
    for name, step in (
        ("Discrete", 0.001),
        ("Thesis", 0.001),
        ("ThesisIk", 0.001),
        ("FineStep", 0.00025),
    ):
        discrete = load_scenario(name)
        assert not discrete.continuous
        assert discrete.integration_label() == f"time step {step:g} s"
    # The behaviours' variants run on the default plant.
    for name in ("Catcher", "Camera", "NoTorqueLimits"):
        assert load_scenario(name).continuous


@pytest.mark.parametrize(
    "overrides, words",
    [
        # A continuous plant under an integrator that ignores the PD actuators and couplers.
        ("{simulator_config: {integration_scheme: runge_kutta3}}", "integration_scheme: cenic"),
        # An integrator's setting on a discrete plant, which has nothing to integrate.
        (
            "{plant: {time_step: 0.001}, simulator_config: {accuracy: 1.0e-6}}",
            "applies to a continuous plant",
        ),
        # A step limit equal to the control period: the sliver steps that blow CENIC up.
        ("{simulator_config: {max_step_size: 0.001}}", "max_step_size"),
        ("{simulator_config: {accuracy: 0.5}}", "accuracy"),
        ("{simulator_config: {use_error_control: false}}", "use_error_control"),
    ],
)
def test_a_continuous_plant_needs_cenic_with_error_control_and_a_step_limit_above_the_events(
    overrides, words
):
    with pytest.raises(ValueError, match=words):
        load_scenario(overrides=overrides).validate()


def test_a_continuous_plant_takes_a_camera_only_if_its_events_fall_on_control_events():
    """Camera events a hair from control events would leave sliver steps: 60 Hz (its 50 ms
    sample rounds unlike the 50th control event) and 20 Hz are refused, 50-200 Hz taken."""
    for rate, ok in ((50.0, True), (100.0, True), (200.0, True), (60.0, False), (20.0, False)):
        overrides = f"{{sensing: {{mode: camera, rate_hz: {rate}}}}}"
        if ok:
            load_scenario(overrides=overrides).validate()
        else:
            with pytest.raises(ValueError, match="camera's period"):
                load_scenario(overrides=overrides).validate()
    # On the discrete plant any rate goes (its steps are fixed; there is no sliver).
    load_scenario("Discrete", overrides="{sensing: {mode: camera, rate_hz: 60.0}}").validate()


def test_the_command_line_refuses_a_bad_cenic_setting_in_one_line(capsys):
    code = run_cli(
        ["catch", "--target", "0.2", "0.14", "--set", "{simulator_config: {max_step_size: 0.001}}"]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert "max_step_size" in err and "Traceback" not in err


@pytest.mark.parametrize("feedforward", [False, True])
def test_under_cenic_the_pd_gets_no_desired_velocity_and_its_torque_is_still_the_pds(feedforward):
    """Drake 1.51.1's CENIC applies a PD actuator's desired velocity with the wrong sign, so the
    diagram feeds the plant's PD vd = 0 and qd + (Kd / Kp) vd: the torque the plant applies is
    then -Kp (q - qd) - Kd (v - vd) of the sources' own qd and vd, mid-reach, and the
    actuation input stays unconnected (a connected one CENIC finite-differences every step).
    With the arm's feedforward (the Catcher scenario's) it is folded in as qd + tau_ff / Kp, so
    the torque is the PD's plus ArmFeedforward's output, the input still unconnected."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    scenario = load_scenario(overrides=QUICK)
    scenario.arm_feedforward = scenario.hand_feedforward = feedforward
    built = diagram_module.build_catch_diagram(scenario)
    context = built.new_context(scenario.random_seed)
    simulator = Simulator(built.diagram, context)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    # The ball 0.1 m before the plane, so that the arm is moving at once.
    built.set_initial_state(context, [0.2, 0.45, 0.14], [0.0, -3.0, 0.0])
    simulator.AdvanceTo(0.02)
    plant, arm = built.plant, built.arm
    plant_context = plant.GetMyContextFromRoot(context)
    n = plant.num_actuated_dofs(arm)
    desired = plant.get_desired_state_input_port(arm).Eval(plant_context)
    assert np.all(desired[n:] == 0.0)
    assert not plant.get_actuation_input_port(arm).HasValue(plant_context)
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(arm)]
    # The desired state as its sources give it: the arm's plan (JOINT_NAMES order), the hand's
    # sequencer (its digits' order), each actuator's by its joint's name.
    arm_desired = (
        built.diagram.GetSubsystemByName("trajectory_source")
        .GetOutputPort("desired_state")
        .Eval(built.trajectory_source.GetMyContextFromRoot(context))
    )
    grasp = built.diagram.GetSubsystemByName("grasp")
    hand = grasp.GetOutputPort("hand_desired_state").Eval(grasp.GetMyContextFromRoot(context))
    digits = [d.joint for d in built.digits]
    qd = {**dict(zip(JOINT_NAMES, arm_desired[:6])), **dict(zip(digits, hand[: len(digits)]))}
    vd = {**dict(zip(JOINT_NAMES, arm_desired[6:])), **dict(zip(digits, hand[len(digits) :]))}
    assert np.abs(arm_desired[6:]).max() > 0.1  # rad/s: the reach is under way
    expected = []
    for a in actuators:
        joint, gains = a.joint(), a.get_controller_gains()
        q, v = joint.GetOnePosition(plant_context), joint.GetOneVelocity(plant_context)
        name = joint.name()
        expected.append(-gains.p * (q - qd[name]) - gains.d * (v - vd[name]))
    tau_ff = np.zeros(n)
    if feedforward:
        system = built.diagram.GetSubsystemByName("arm_feedforward")
        tau_ff = system.GetOutputPort("actuation").Eval(system.GetMyContextFromRoot(context))
        assert np.abs(tau_ff).max() > 1.0  # N m: gravity and the reach's
    applied = plant.get_net_actuation_output_port(arm).Eval(plant_context)
    # (The plant clamps the sum to each motor's limit: the defaults apply them.)
    limit = np.array([a.effort_limit() for a in actuators])
    total = np.clip(np.asarray(expected) + tau_ff, -limit, limit)
    np.testing.assert_allclose(applied, total, rtol=1e-9, atol=1e-9)
    # The negative control: the plant's PD with vd = 0 and the sources' own qd is another torque.
    without = [
        e - a.get_controller_gains().d * vd[a.joint().name()] for e, a in zip(expected, actuators)
    ]
    wrong = np.clip(np.asarray(without) + tau_ff, -limit, limit)
    assert np.abs(np.asarray(applied) - wrong).max() > 1.0  # N m


def test_cenic_resolves_the_bounce_that_the_discrete_step_damps():
    """Point contact, its steps bounded by the catch's 1 ms events: CENIC at the default 1e-5
    is within 0.05 of the law on a rigid surface at 3, 5 and 7 m/s (the issue's criterion;
    measured 0.020 / 0.049 / 0.038) and within 0.025 on the pads, at 1e-6 within 0.03 on
    rigid; the discrete 1 ms step is 0.34 off on rigid at 5 m/s (0.36 against 0.70) and 0.10
    on the pads."""
    cases = [("rigid", speed, 1e-5, 0.05) for speed in (3.0, 5.0, 7.0)]
    cases += [("padding", 5.0, 1e-5, 0.025), ("rigid", 5.0, 1e-6, 0.03)]
    for surface, speed, accuracy, within in cases:
        law = reference_bounce(surface, "point", speed).restitution
        cenic = simulate_bounce(surface, "point", speed, 0.0, accuracy=accuracy).restitution
        discrete = simulate_bounce(surface, "point", speed, 1e-3).restitution
        assert abs(cenic - law) < within, (surface, speed, cenic, law)
        assert abs(cenic - law) < abs(discrete - law) - 0.005, (surface, cenic, discrete, law)


@pytest.fixture(scope="module")
def discrete_centre_catch():
    return run_catch(load_scenario("Discrete"), Throw.at_target(0.2, 0.14))


def test_the_cenic_catch_tracks_as_the_discrete_plant_does():
    """The thesis's PD alone (no feedforward) on both plants: the same tracking within 5 %,
    the bounce higher where CENIC resolves it."""
    pd_alone = "{arm_feedforward: false}"
    throw = Throw.at_target(0.2, 0.14)
    run = run_catch(load_scenario(overrides=pd_alone), throw).result
    discrete = run_catch(load_scenario("Discrete", overrides=pd_alone), throw).result
    assert run.verdict == discrete.verdict == "caught"
    assert run.first_touch == "palm" and run.accuracy == pytest.approx(1e-5)
    assert run.time_step_s == 0.0 and discrete.accuracy is None
    assert discrete.time_step_s == pytest.approx(1e-3)
    assert run.max_position_error_mm == pytest.approx(discrete.max_position_error_mm, rel=0.05)
    assert run.mean_position_error_mm == pytest.approx(discrete.mean_position_error_mm, rel=0.05)
    # The resolved bounce: the ball rises higher from the palm (19.5 mm against 15.6).
    assert run.rebound_mm > 1.1 * discrete.rebound_mm


def test_with_the_feedforward_both_plants_track_within_the_thesiss_error(
    centre_catch, discrete_centre_catch
):
    """The defaults (feedforward on) on both plants: caught, the palm first, both before the
    catch within the thesis's 8.4 mm (section 6.3), and CENIC's bounce the higher."""
    run, discrete = centre_catch.result, discrete_centre_catch.result
    assert run.verdict == discrete.verdict == "caught"
    assert run.first_touch == discrete.first_touch == "palm"
    assert (
        max(run.max_position_error_before_catch_mm, discrete.max_position_error_before_catch_mm)
        < 8.4
    )
    assert run.rebound_mm > 1.1 * discrete.rebound_mm


def test_without_the_desired_velocity_workaround_the_forearm_lags(monkeypatch, centre_catch):
    """The negative control of the workaround: with the plant's PD given vd (Drake's sign),
    the reach lags by far more. (When Drake fixes its sign, this test fails: then drop the
    workaround.)"""
    monkeypatch.setattr(diagram_module, "CENIC_DESIRED_VELOCITY_WORKAROUND", False)
    scenario = load_scenario()
    lagging = simulate_catch(
        diagram_module.build_catch_diagram(scenario), scenario, Throw.at_target(0.2, 0.14)
    )
    assert lagging.result.verdict == "caught"
    assert lagging.result.max_position_error_mm > 1.4 * centre_catch.result.max_position_error_mm


def test_a_study_of_a_continuous_plant_labels_its_accuracies():
    row = {
        "target_x": "0.2",
        "target_h": "0.14",
        "verdict": "caught",
        "max_position_error_mm": "6.0",
        "mean_position_error_mm": "2.0",
    }
    study = Study(
        [1e-5, 2.5e-6],
        ["point"],
        {("point", 1e-5): {15: row}, ("point", 2.5e-6): {15: row}},
        parameter="accuracy",
    )
    assert "verdict at accuracy 1e-05 / 2.5e-06 |" in study.table()
    assert study.summary()["accuracies"] == [1e-5, 2.5e-6]
    assert study.converged()


def test_the_bounce_command_refuses_an_accuracy_whose_sixteenth_is_too_fine(capsys):
    """catchbot bounce runs CENIC at the accuracy and a sixteenth of it; 1e-8 / 16 is past the
    finest accuracy allowed, so it is refused in one line before anything runs."""
    assert run_cli(["bounce", "--accuracy", "1e-8", "--speeds", "5"]) == 2
    err = capsys.readouterr().err
    assert "--accuracy" in err and "sixteenth" in err and len(err.strip().splitlines()) == 1


def test_a_continuous_run_ends_on_a_control_event_and_a_discrete_one_where_its_phases_end():
    """duration_for snaps a continuous plant's run to the control grid (an end a hair past an
    event is a sliver step, which Drake 1.51.1's CENIC fails on); the discrete plant's is the
    phases' own end."""
    from catchbot.experiment import duration_for

    continuous, discrete = load_scenario(), load_scenario("Discrete")
    t_catch = 0.7503  # s, off the 1 ms grid
    end = discrete.phases(t_catch).release + discrete.settle_time_s
    assert duration_for(discrete, t_catch) == end
    snapped = duration_for(continuous, t_catch)
    k = round(snapped / continuous.control_period_s)
    assert snapped == k * continuous.control_period_s  # the very number of Drake's k-th event
    assert end <= snapped < end + continuous.control_period_s
