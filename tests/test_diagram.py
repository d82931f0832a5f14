"""The catch diagram: the plant's settings, the PD law, holding the home pose (the thesis's
tuning test), the ball's bounce on the palm, and whole catches with their verdicts."""

import dataclasses

import numpy as np
import pytest
from pydrake.multibody.plant import DiscreteContactApproximation
from pydrake.systems.analysis import Simulator

from catchbot import metrics
from catchbot.arm_model import load_bin_geometry
from catchbot.diagram import build_catch_diagram
from catchbot.experiment import Throw, measure_palm_restitution, run_catch
from catchbot.kinematics import JOINT_NAMES, Q_HOME, R_W_T, forward_kinematics
from catchbot.scenario import Scenario, load_scenario
from catchbot.scene import build_held_scene


def _held_scene(scenario, q_arm=Q_HOME):
    """The scene alone, its PD holding q_arm with the hand open."""
    held = build_held_scene(scenario, q_arm)
    simulator = Simulator(held.diagram, held.context)
    return held.scene, simulator, held.plant_context, held.actuator_joints


@pytest.mark.parametrize(
    "model,drake_model", [("point", "point"), ("hydroelastic", "hydroelastic_with_fallback")]
)
def test_plant_is_continuous_or_discrete_sap_with_the_configured_contact_model(model, drake_model):
    """The default plant is continuous (CENIC integrates it); `Discrete`'s is SAP at 1 ms."""
    for scenario, step in ((Scenario(), 0.0), (load_scenario("Discrete"), 1e-3)):
        scenario.contact.model = model
        built = build_catch_diagram(scenario)
        plant = built.plant
        assert plant.time_step() == pytest.approx(step)
        # PD actuators and coupler constraints need SAP ("lagged" is SAP's default flavour).
        if step > 0:
            assert (
                plant.get_discrete_contact_approximation() == DiscreteContactApproximation.kLagged
            )
        assert scenario.plant_config().contact_model == drake_model
        assert plant.num_constraints() == 9  # the digits' coupled joints
        assert plant.num_actuators(built.arm) == 11  # six arm joints, one per digit
        assert plant.num_actuators() == 12  # and the waist's


def test_pd_law_on_a_known_error():
    """tau = -kp (q - q_d) - kd (v - v_d) with Table 5.2's gains, evaluated implicitly (at the
    end of the step), from a known error of the home pose."""
    scenario = load_scenario("Discrete")  # a held scene steps the discrete plant
    scene, simulator, plant_context, names = _held_scene(scenario)
    plant = scene.plant
    error = np.array([0.01, -0.02, 0.015, 0.01, -0.01, 0.02])
    for name, q, e in zip(JOINT_NAMES, Q_HOME, error):
        plant.GetJointByName(name, scene.arm).set_angle(plant_context, q + e)
    simulator.Initialize()
    simulator.AdvanceTo(1e-3)
    tau = plant.get_net_actuation_output_port(scene.arm).Eval(plant_context)
    tau = np.array([tau[names.index(j)] for j in JOINT_NAMES])
    q = np.array([plant.GetJointByName(j, scene.arm).get_angle(plant_context) for j in JOINT_NAMES])
    v = np.array(
        [plant.GetJointByName(j, scene.arm).get_angular_rate(plant_context) for j in JOINT_NAMES]
    )
    kp, kd = np.array([1200, 1000, 1500, 1000, 600, 500]), np.array([5, 3, 5, 3, 2, 2])
    np.testing.assert_allclose(tau, -kp * (q - Q_HOME) - kd * v, rtol=1e-9, atol=1e-9)
    # The heavy shoulder joints barely move in one step: there tau is -kp e itself.
    np.testing.assert_allclose(tau[:4], -kp[:4] * error[:4], rtol=0.1)


def test_arm_holds_the_home_pose_under_gravity_within_a_few_mm():
    """Section 6.1's tuning test: the PD holds the home pose under gravity (< 5 mm)."""
    scenario = load_scenario("Discrete")  # a held scene steps the discrete plant
    scene, simulator, plant_context, _ = _held_scene(scenario)
    plant = scene.plant
    for name, q in zip(JOINT_NAMES, Q_HOME):
        plant.GetJointByName(name, scene.arm).set_angle(plant_context, q)
    X_home = forward_kinematics(Q_HOME)
    palm = plant.GetFrameByName("palm_frame", scene.arm)
    simulator.Initialize()
    worst = 0.0
    for t in np.arange(0.05, 2.0001, 0.05):
        simulator.AdvanceTo(t)
        p = palm.CalcPoseInWorld(plant_context).translation()
        worst = max(worst, np.linalg.norm(R_W_T.T @ p - X_home[:3, 3]))
    assert worst < 5e-3
    assert worst > 1e-5  # gravity does pull it (no hidden gravity compensation)


def _restitution_on_palm(model: str, time_step: float) -> float:
    scenario = load_scenario("Discrete")  # a held scene steps the discrete plant
    scenario.contact.model = model
    scenario.plant.time_step = time_step
    return measure_palm_restitution(scenario, speed=5.0)


@pytest.mark.parametrize("model", ["point", "hydroelastic"])
def test_the_ball_bounces_off_the_padded_palm_as_the_pads_law_says(model):
    """On the real palm (the arm's joints locked) at 5 m/s: the bounce approaches the pads' law
    from below as the step shrinks (SAP's step only removes energy), within 0.05 of it at
    0.25 ms for point contact; hydroelastic pads bounce a little less."""
    from catchbot.bounce import reference_bounce

    law = reference_bounce("padding", "point", 5.0).restitution
    e_coarse = _restitution_on_palm(model, 1e-3)
    e_fine = _restitution_on_palm(model, 2.5e-4)
    assert e_coarse < e_fine < law + 0.01, (e_coarse, e_fine, law)
    assert abs(e_fine - law) < (0.05 if model == "point" else 0.1), (e_fine, law)


def test_grid_centre_is_caught_and_dropped_in_the_bin(centre_catch):
    r = centre_catch.result
    assert r.verdict == "caught" and r.caught and r.in_bin
    np.testing.assert_allclose(r.catch_point_m, [0.2, 0.35, 0.14], atol=1e-12)
    assert r.held_from_s <= r.catch_time_s + 0.05
    assert r.held_until_s >= r.release_time_s
    assert r.sim_time_s >= 2.2
    # In the range of the thesis's (max 13.6 mm, mean 3.5 mm, max 4.3 deg).
    assert r.max_position_error_mm <= 13.6
    assert r.mean_position_error_mm <= 3.5
    assert r.max_orientation_error_deg <= 4.3
    assert r.max_geodesic_error_deg < 10.0
    assert len(r.peak_torque_nm) == 6 and min(r.peak_torque_nm) > 0.0


def test_verdict_evidence_is_consistent(centre_catch):
    """The time series behind the verdict: the ball was in the closed hand from the impact to
    the release, and ends inside the bin."""
    run = centre_catch
    t, r = run.t, run.result
    holding = (t >= r.held_from_s) & (t <= r.release_time_s)
    assert np.all(run.hand_closed[holding] == 1.0)
    bin_geometry = load_bin_geometry(Scenario().bin_position)
    assert bin_geometry.inner_size_xy == (0.30, 0.30) and bin_geometry.wall_height == 0.25
    assert bin_geometry.contains(run.p_WBall[-1], np.zeros(3))
    # ... and a ball beside the bin, or above its rim, is not in it.
    assert not bin_geometry.contains(run.p_WBall[-1] + [0.3, 0.0, 0.0], np.zeros(3))
    assert not bin_geometry.contains(bin_geometry.floor_center + [0, 0, 0.3], np.zeros(3))
    assert not bin_geometry.contains(run.p_WBall[-1], [0.0, 0.0, 2.0])  # fast enough to leave


def test_same_throw_gives_the_same_numbers(centre_catch):
    again = run_catch(load_scenario(), Throw.at_target(0.2, 0.14)).result.to_dict()
    first = centre_catch.result.to_dict()
    for d in (again, first):
        d.pop("wall_time_s")
    assert again == first


def test_hydroelastic_catch_at_the_grid_centre():
    scenario = load_scenario("Defaults")
    scenario.contact.model = "hydroelastic"
    r = run_catch(scenario, Throw.at_target(0.2, 0.14)).result
    assert r.verdict == "caught", r
    assert r.max_position_error_mm <= 13.6 and r.max_orientation_error_deg <= 4.3


def test_a_hand_that_closes_late_misses_the_ball():
    """And the missed run ends when the ball lies on the floor; run to its end (catchbot catch
    --full-run) it has the same verdict, decided at the same time, and goes on to the run's
    time bound."""
    from catchbot.ballistics import plane_crossing
    from catchbot.experiment import duration_for

    scenario = load_scenario(overrides="{grasp: {close_lead_s: -0.5}}")  # 0.5 s after impact
    throw = Throw.at_target(0.2, 0.14)
    r = run_catch(scenario, throw).result
    assert r.verdict == "missed"
    assert not r.caught and r.held_from_s is None
    bound = duration_for(scenario, plane_crossing(throw.p_WBall, throw.v_WBall).time)
    assert r.sim_time_s == pytest.approx(r.outcome_decided_s) and r.sim_time_s < bound - 0.5
    full = run_catch(scenario, throw, run_to_end=True).result
    assert full.verdict == "missed" and full.outcome_decided_s == r.outcome_decided_s
    assert full.sim_time_s == pytest.approx(bound, abs=1e-9)


def test_a_ball_out_of_reach_is_unreachable_and_the_arm_stays_home():
    run = run_catch(load_scenario(), Throw.at_target(1.5, 0.0))
    assert run.result.verdict == "unreachable"
    assert run.result.max_position_error_mm < 5.0  # it held the home pose
    assert "out of the arm's reach" in run.result.note
    # Decided at the first step: the single exact measurement's plan failed for good.
    assert run.result.outcome_decided_s <= 0.002 and run.result.sim_time_s <= 0.002


def test_a_camera_decides_unreachable_once_the_ball_is_past_the_plane():
    """A camera may still predict a reachable catch until the ball passes the plane; then the
    run ends (not 2.4 s later), and a catch out of reach is tried again only when it moves."""
    run = run_catch(load_scenario("Camera"), Throw.at_target(1.5, 0.0))
    r = run.result
    assert r.verdict == "unreachable" and r.first_touch is None
    crossing_t = run.crossing[0] if run.crossing else None
    assert crossing_t is not None and crossing_t < r.outcome_decided_s < crossing_t + 0.05


def test_hold_check_looks_in_every_direction():
    """A ball touching two digits but 20 cm to the side of the palm is not held."""
    t = np.arange(0.0, 1.0, 0.001)
    contacts = np.zeros((len(t), 7))
    contacts[:, 1:3] = 1.0  # two digits "touch" it
    closed = np.ones(len(t))
    beside = np.tile([0.0, 0.20, 0.0], (len(t), 1))
    assert metrics.analyse_hold(t, beside, contacts, closed).first_held is None
    inside = np.tile([0.0, 0.0, 0.0], (len(t), 1))
    hold = metrics.analyse_hold(t, inside, contacts, closed)
    assert hold.first_held == 0.0 and hold.held_until == pytest.approx(t[-1])
    above = np.tile([0.0, 0.0, 0.2], (len(t), 1))
    assert metrics.analyse_hold(t, above, contacts, closed).first_held is None


def test_one_diagram_serves_every_throw_as_a_new_one_would():
    """run_catch builds a scenario's diagram once per process and gives each run a fresh
    context: a run on the reused diagram equals one on a newly built diagram, and a camera's
    seed, a parameter of the context, still makes each seed's draws its own. (The camera on the
    discrete plant: the cache does not depend on the plant, and a camera catch costs three
    times as much under CENIC.)"""
    from catchbot import experiment

    scenario = load_scenario("Camera", overrides="{plant: {time_step: 0.001}}")
    first = run_catch(scenario, Throw.at_target(0.2, 0.14)).result.to_dict()
    reused = experiment.cached_catch_diagram(scenario)
    assert (
        experiment.cached_catch_diagram(
            load_scenario("Camera", overrides="{plant: {time_step: 0.001}}")
        )
        is reused
    )
    again = run_catch(scenario, Throw.at_target(0.2, 0.14)).result.to_dict()
    experiment._DIAGRAMS.clear()  # a diagram built anew for the next run
    fresh = run_catch(scenario, Throw.at_target(0.2, 0.14)).result.to_dict()
    assert experiment.cached_catch_diagram(scenario) is not reused
    for r in (first, again, fresh):
        r.pop("wall_time_s")
    assert again == fresh == first
    other = dataclasses.replace(scenario, random_seed=1)
    r = run_catch(other, Throw.at_target(0.2, 0.14)).result
    assert r.prediction_error_by_lead_mm != first["prediction_error_by_lead_mm"]


def test_a_held_scene_with_a_zero_force_wired_flies_the_ball_as_without():
    """build_held_scene(zero_force=True) (what catch_benchmark.py times) wires the plant's
    applied-force input, and the force it wires is zero: the thrown ball's flight is the same
    to 1e-12 m. The negative control: a held scene without it has the input unwired."""
    scenario = load_scenario("Discrete")
    ends = []
    for wired in (False, True):
        held = build_held_scene(scenario, zero_force=wired)
        port = held.scene.plant.get_applied_spatial_force_input_port()
        assert port.HasValue(held.plant_context) == wired
        held.set_ball([0.0, 2.0, 0.3], [0.0, -4.0, 2.0])
        simulator = Simulator(held.diagram, held.context)
        simulator.AdvanceTo(0.1)
        ends.append(held.scene.plant.GetPositions(held.plant_context, held.scene.ball)[4:])
    assert np.allclose(ends[0], ends[1], atol=1e-12, rtol=0.0)
    assert np.linalg.norm(ends[0] - [0.0, 1.6, 0.45]) < 0.06  # it flew (0.4 m along -y)


def test_a_log_period_whose_events_leave_sliver_steps_is_refused():
    """On the continuous plant, logs at a period whose event times do not round as the control
    events' do (0.05 s, 0.1 s) are refused with the reason; 2 ms and 10 ms build, and so does
    any period on the discrete plant (its steps are fixed)."""
    scenario = load_scenario("Defaults")
    for bad in (0.05, 0.1, 0.0015):
        with pytest.raises(ValueError, match="sliver steps"):
            build_catch_diagram(scenario, log_period=bad)
    for good in (0.002, 0.01):
        built = build_catch_diagram(scenario, log_period=good)
        assert built.loggers["ball_state"].get_input_port().size() == 13
    build_catch_diagram(load_scenario("Discrete"), log_period=0.05)


def test_a_users_controller_wired_to_the_station_holds_the_arm():
    """The station's ports (catchbot.scene.build_station, as hardware_sim's): a user's own
    controller, a constant desired state on ``arm.desired_state``, holds the home pose within a
    few mm on the continuous plant under CENIC; the same controller asking for another pose
    moves the arm there (the port really drives the PD). The station's outputs are exported by
    name, and an unknown name is refused with the names there are."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from catchbot.experiment import new_simulator
    from catchbot.scene import STATION_OUTPUTS, add_scene

    scenario = Scenario()
    reached = {}
    for name, q_target in (("home", Q_HOME), ("moved", Q_HOME + np.r_[0.2, 0, 0, -0.2, 0, 0])):
        builder = DiagramBuilder()
        scene = add_scene(builder, scenario)
        names = scene.actuator_joints
        q_d = dict(zip(JOINT_NAMES, q_target))
        q_d.update({d.joint: d.open_rad for d in scene.digits})
        desired = np.concatenate([[q_d[n] for n in names], np.zeros(len(names))])
        controller = builder.AddSystem(ConstantVectorSource(desired))
        builder.Connect(controller.get_output_port(), scene.port("arm.desired_state"))
        diagram = builder.Build()
        simulator = new_simulator(diagram, scenario)
        context = simulator.get_mutable_context()
        plant_context = scene.plant.GetMyMutableContextFromRoot(context)
        for joint, q in zip(JOINT_NAMES, Q_HOME):
            scene.plant.GetJointByName(joint, scene.arm).set_angle(plant_context, q)
        simulator.AdvanceTo(0.5)
        joints = [scene.plant.GetJointByName(j, scene.arm) for j in JOINT_NAMES]
        q_arm = [joint.get_angle(plant_context) for joint in joints]
        reached[name] = forward_kinematics(np.array(q_arm))[:3, 3]
        np.testing.assert_allclose(q_arm, q_target, atol=0.02)
    assert np.linalg.norm(reached["moved"] - reached["home"]) > 0.02  # it moved the arm
    built = build_catch_diagram(scenario)
    exported = {
        built.diagram.get_output_port(i).get_name() for i in range(built.diagram.num_output_ports())
    }
    assert set(STATION_OUTPUTS) | {"catch", "plan"} <= exported
    with pytest.raises(KeyError, match="no port 'arm.torque'; it has"):
        built.scene.port("arm.torque")


def test_the_catch_diagrams_ports_carry_typed_values():
    """The exported ``catch`` and ``plan`` outputs: NoCatch and NO_PLAN before anything is
    measured, then the predictor's PredictedCatch and the source's PlanRecord of the plan the
    arm follows, whose phases are the scenario's (Scenario.phases) for its catch time."""
    from catchbot.contract import NO_PLAN, NoCatch, PlanRecord
    from catchbot.experiment import new_simulator
    from catchbot.prediction import PredictedCatch

    scenario = Scenario()
    built = build_catch_diagram(scenario)
    context = built.new_context(0)
    throw = Throw.at_target(0.2, 0.14)
    built.set_initial_state(context, throw.p_WBall, throw.v_WBall)
    catch_port = built.diagram.GetOutputPort("catch")
    plan_port = built.diagram.GetOutputPort("plan")
    assert isinstance(catch_port.Eval(context), NoCatch)
    assert plan_port.Eval(context) is NO_PLAN
    simulator = new_simulator(built.diagram, scenario, context)
    simulator.AdvanceTo(0.01)
    catch, record = catch_port.Eval(context), plan_port.Eval(context)
    assert isinstance(catch, PredictedCatch) and isinstance(record, PlanRecord)
    assert record.following and record.catch == catch
    assert record.phases == scenario.phases(catch.t)
    assert record.plan.task.t_drop == pytest.approx(record.phases.at_drop)
