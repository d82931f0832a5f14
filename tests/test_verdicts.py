"""What a verdict rests on: the ball's free flight against the analytic parabola, "held" judged
from the measured digits and a region inside the closed hand, and a run that ends once its
outcome can no longer change (the ball trapped in the bin, or on the room's floor)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from catchbot import metrics
from catchbot.arm_model import load_bin_geometry
from catchbot.ballistics import ballistic_state, plane_crossing, thesis_throw
from catchbot.diagram import build_catch_diagram
from catchbot.experiment import Throw, cached_catch_diagram, run_catch
from catchbot.kinematics import JOINT_NAMES
from catchbot.prediction import PredictedCatch
from catchbot.scenario import Scenario, load_scenario


@pytest.mark.parametrize("time_step", [1e-3, 5e-4])
def test_free_flight_is_the_predicted_parabola_at_every_step(time_step):
    """The discrete plant's ball flies the parabola of the throw (p0, v0) within 0.1 mm, and the
    predictor's catch point is where the simulated ball crosses the plane."""
    scenario = Scenario()
    scenario.plant.time_step = time_step
    throw = Throw.at_target(1.5, 0.0)  # out of reach: the arm stays home, the ball flies free
    built = build_catch_diagram(scenario)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.set_initial_state(context, throw.p_WBall, throw.v_WBall)
    simulator.Initialize()
    crossing = plane_crossing(throw.p_WBall, throw.v_WBall)
    simulator.AdvanceTo(crossing.time + 0.01)
    log = built.loggers["ball_state"].FindLog(context)
    t, p = log.sample_times(), log.data()[4:7].T
    expected = np.array([ballistic_state(throw.p_WBall, throw.v_WBall, ti)[0] for ti in t])
    assert np.abs(p - expected).max() < 1e-4
    # The predictor saw the throw's own velocity (the sensor undoes the half-step offset).
    catch = built.predictor.GetOutputPort("catch").Eval(
        built.predictor.GetMyContextFromRoot(context)
    )
    np.testing.assert_allclose(catch.p_W, crossing.p_WBall, atol=1e-9)
    # Negative control: started at v0 itself the ball falls g h t / 2 below (3.7 mm at 1 ms).
    built = build_catch_diagram(scenario)
    simulator2 = Simulator(built.diagram)
    context2 = simulator2.get_mutable_context()
    built.set_initial_state(context2, throw.p_WBall, throw.v_WBall)
    plant_context = built.plant.GetMyMutableContextFromRoot(context2)
    v = built.plant.GetVelocities(plant_context, built.ball)
    v[3:] = throw.v_WBall
    built.plant.SetVelocities(plant_context, built.ball, v)
    simulator2.AdvanceTo(round(crossing.time / time_step) * time_step)  # a step's end
    z = built.plant.GetPositions(plant_context, built.ball)[6]
    z_expected = ballistic_state(throw.p_WBall, throw.v_WBall, context2.get_time())[0][2]
    assert z_expected - z == pytest.approx(9.81 * time_step * context2.get_time() / 2, rel=0.05)


def test_a_held_ball_lies_well_inside_the_hold_region(centre_catch):
    """The region is not tuned to the edge of what a caught ball does: 10 mm inside it."""
    run, r = centre_catch, centre_catch.result
    assert r.verdict == "caught"
    held = (run.t >= r.held_from_s) & (run.t <= r.held_until_s)
    p_P = metrics.ball_in_palm_frame(run.p_WBall, metrics.palm_poses(run.q))[held]
    for axis, (low, high) in zip(range(3), metrics.HOLD_REGION_P.values()):
        assert low + 0.01 <= p_P[:, axis].min() and p_P[:, axis].max() <= high - 0.01


def test_a_ball_on_the_back_of_the_closed_fingers_is_not_held():
    """The issue's throw: with the hand closing at the contact and no squeeze, the ball bounces
    onto the back of the closing fingers and rides there 33-72 mm above the palm. That was
    "held" for 275 ms when the commanded closure and a box 75 mm deep judged it."""
    # The situation arises with the first sessions' foam ball and rigid hand (the Thesis
    # scenario); the padded hand and rolled palm of the defaults do not let the ball get there.
    scenario = load_scenario("Thesis", overrides="{grasp: {close_lead_s: 0.0, squeeze_rad: 0.0}}")
    run = run_catch(scenario, Throw.at_target(-0.0491, 0.0371, 4.642, 55.76))
    p_P = metrics.ball_in_palm_frame(run.p_WBall, metrics.palm_poses(run.q))
    on_back = (p_P[:, 2] > 0.033) & (run.hand_closed > 0.5)
    assert on_back.sum() > 100  # the situation happens (> 0.1 s) ...
    assert run.result.held_from_s is None and run.result.verdict == "missed"  # ... not held


def test_hold_needs_the_measured_digits_closed_round_the_ball():
    t = np.arange(0.0, 0.5, 0.001)
    contacts = np.zeros((len(t), 7))
    contacts[:, 0] = 1.0  # on the palm
    inside = np.zeros((len(t), 3))
    assert metrics.analyse_hold(t, inside, contacts, np.full(len(t), 0.9)).first_held == 0.0
    # Commanded closed but the digits (measured) still open: not held.
    assert metrics.analyse_hold(t, inside, contacts, np.full(len(t), 0.2)).first_held is None
    closure = metrics.digit_closure(np.array([[0.2, 1.0], [1.5, 1.0]]), [0.2, 0.2], [1.5, 1.0])
    np.testing.assert_allclose(closure, [0.0, 1.0])


def test_a_caught_run_ends_once_the_ball_is_trapped_in_the_bin(centre_catch):
    r = centre_catch.result
    assert r.outcome_decided_s == pytest.approx(r.sim_time_s)
    assert r.release_time_s < r.outcome_decided_s < r.release_time_s + Scenario().settle_time_s
    # Trapped: inside the walls and with too little energy to climb over the rim.
    bin_geometry = load_bin_geometry(Scenario().bin_position)
    assert bin_geometry.contains(
        np.array(r.ball_final_position_m), np.array([0.0, 0.0, r.ball_final_speed_m_s])
    )


def test_the_run_reads_the_ball_and_the_torques_at_every_integrator_step():
    """What a continuous run reads at the end of each integrator step: the ball's position and
    velocity from its free joint's state (the OutcomeMonitor's, and the drag's damping's) are
    the plant's kinematics to the bit, through flight, impact, carry and the bin; the per-step
    actuation log holds the net actuation at every step, at the steps' own times; and the
    torques' peaks are read from it, not from the 1 ms log."""
    scenario = load_scenario()
    built = cached_catch_diagram(scenario)  # the diagram run_catch uses
    plant = built.plant
    body = plant.GetBodyByName("ball", built.ball)
    (joint,) = [plant.get_joint(i) for i in plant.GetJointIndices(built.ball)]
    port = plant.get_net_actuation_output_port(built.arm)
    seen, roots = [], []

    def record(root_context):
        context = plant.GetMyContextFromRoot(root_context)
        x = plant.GetPositionsAndVelocities(context, built.ball)
        seen.append(
            [
                root_context.get_time(),
                *x[4:7],
                *x[10:13],
                *plant.EvalBodyPoseInWorld(context, body).translation(),
                *plant.EvalBodySpatialVelocityInWorld(context, body).translational(),
                *joint.get_translational_velocity(context),
                *port.Eval(context),
            ]
        )
        roots[:] = [root_context]

    run = run_catch(scenario, Throw.at_target(0.2, 0.14), after_each_step=record)
    assert run.result.verdict == "caught"
    seen = np.array(seen)
    t, state_p, state_v = seen[:, 0], seen[:, 1:4], seen[:, 4:7]
    np.testing.assert_array_equal(state_p, seen[:, 7:10])
    np.testing.assert_array_equal(state_v, seen[:, 10:13])
    np.testing.assert_array_equal(state_v, seen[:, 13:16])
    # It flew (5.2 m/s), and moved along every axis (the arm carried it to the bin).
    assert np.linalg.norm(state_v, axis=1).max() > 5.0 and np.ptp(state_p, axis=0).min() > 0.05
    log = built.loggers["step_actuation"].FindLog(roots[0])
    np.testing.assert_array_equal(log.sample_times(), t)
    np.testing.assert_array_equal(log.data().T, seen[:, 16:])
    # The steps are not the 1 ms log's grid: the integrator refines the impact.
    assert len(t) > 1.3 * len(run.t)
    names = built.actuator_joints
    arm = np.abs(seen[:, 16:][:, [names.index(j) for j in JOINT_NAMES]])
    assert run.result.peak_torque_nm == arm.max(axis=0).tolist()
    on_grid = np.abs(run.torque).max(axis=0)  # the 1 ms log's peaks: lower somewhere
    assert (on_grid <= arm.max(axis=0)).all() and (on_grid < arm.max(axis=0)).any()


def test_a_missed_ball_ends_on_the_room_floor_and_the_bin_stands_on_it():
    scenario = load_scenario(overrides="{grasp: {close_lead_s: -0.5}}")  # a hand 0.5 s late
    run = run_catch(scenario, Throw.at_target(0.2, 0.14))
    r = run.result
    assert r.verdict == "missed"
    # Decided once the ball is on the floor, before the thesis's 2.2 s: nothing after it can
    # bring the ball to the bin.
    assert r.outcome_decided_s == pytest.approx(r.sim_time_s)
    assert r.outcome_decided_s < scenario.min_duration_s - 0.5
    # On the floor, not below it: the floor's collision box reaches far past the room drawn.
    assert r.ball_final_position_m[2] == pytest.approx(scenario.floor_z + 0.025, abs=3e-3)
    # The bin's stand reaches from the underside of the bin's floor down to the room's floor.
    built = build_catch_diagram(scenario)
    inspector = built.scene_graph.model_inspector()
    stand = [g for g in inspector.GetAllGeometryIds() if inspector.GetName(g).endswith("stand")]
    assert len(stand) == 2  # collision and visual
    size = inspector.GetShape(stand[0])
    assert size.height() == pytest.approx(scenario.bin_position[2] - 0.005 - scenario.floor_z)


def test_torques_are_split_by_phase_at_the_catch_times():
    from catchbot.measurement import PHASES, phase_peaks

    t = np.arange(0.0, 3.0, 0.001)
    torque = np.zeros((len(t), 6))
    marks = {"reach": 0.5, "closing": 0.74, "impact": 0.77, "carry": 1.5, "release": 2.5}
    for k, at in enumerate(marks.values()):
        torque[np.argmin(abs(t - at)), k] = 10.0 + k  # one spike in each phase, its own joint
    phases = Scenario().phases(0.75)  # the hand closes at 0.73 s, opens at 1.95 s
    peaks = phase_peaks(t, torque, phases, impact_time=0.752)
    for k, phase in enumerate(PHASES):
        expected = np.zeros(6)
        expected[k] = 10.0 + k
        np.testing.assert_array_equal(peaks[f"peak_torque_{phase}_nm"], expected)
    # No catch: everything is the reach.
    none = phase_peaks(t, torque, None, None)
    assert none["peak_torque_reach_nm"][:5] == [10.0, 11.0, 12.0, 13.0, 14.0]
    assert none["peak_torque_impact_nm"] == [0.0] * 6


def test_torque_limits_are_applied_only_when_the_scenario_says_so():
    from catchbot.measurement import torque_limits

    limits = dict(
        zip(
            ["shoulder_1", "shoulder_2", "shoulder_3", "elbow", "forearm", "wrist"], torque_limits()
        )
    )
    assert limits["wrist"] == 15.0 and limits["shoulder_1"] == 150.0
    for apply in (False, True):
        scenario = Scenario()
        scenario.apply_torque_limits = apply
        built = build_catch_diagram(scenario)
        wrist = built.plant.GetJointActuatorByName("wrist", built.arm).effort_limit()
        assert wrist == (15.0 if apply else np.inf)


def test_the_phases_have_one_owner_and_the_hand_opens_when_the_arm_is_at_the_drop():
    """The issue's case: a longer hold used to open the hand 0.4 s before the arm reached the
    drop pose; now the release follows the plan."""
    scenario = load_scenario(overrides="{plan: {hold_s: 0.6}}")
    phases = scenario.phases(0.75)
    assert phases.at_drop == pytest.approx(0.75 + 0.6 + 1.0)
    assert phases.release == phases.at_drop  # no pause by default
    assert phases.open == pytest.approx(phases.release + scenario.grasp.open_duration_s)
    # The diagram's trajectory source hands the grasp these phases with the plan it follows.
    built = build_catch_diagram(scenario)
    source = built.trajectory_source
    context = source.CreateDefaultContext()
    c = plane_crossing(*thesis_throw(0.2, 0.14))
    source.get_input_port().FixValue(context, PredictedCatch(0.75, c.p_WBall, c.v_WBall))
    Simulator(source, context).AdvanceTo(0.0015)
    plan = source.GetOutputPort("plan").Eval(context)
    assert plan.phases == phases
    assert built.grasp.is_closed(phases.at_drop - 0.01, plan)
    assert not built.grasp.is_closed(phases.at_drop + 0.01, plan)


def test_the_replay_camera_looks_at_the_arm_from_a_couple_of_metres():
    from catchbot.experiment import frame_camera

    class Camera:
        def SetCameraPose(self, camera, target):
            self.camera, self.target = np.asarray(camera), np.asarray(target)

    camera = Camera()
    frame_camera(camera, Throw.at_target(0.2, 0.14), Scenario().bin_position)
    assert np.linalg.norm(camera.target) < 1.0  # near the shoulder, bin and catch point
    assert 1.5 < np.linalg.norm(camera.camera - camera.target) < 3.0  # not a speck


def test_a_ball_that_meets_the_forearm_first_is_not_caught(centre_catch):
    """At (0.1, 0.14) the thesis's rule (its roll, its wide wrist) puts the forearm in the ball's
    path: the planner's clearance says so before the throw (negative) and the simulation agrees
    (the ball touches the forearm before the hand: hit_arm, though it ends up held and binned).
    The defaults' plan keeps the path clear and the hand touches first."""
    from catchbot.ballistics import plane_crossing
    from catchbot.clearance import ArmClearance
    from catchbot.kinematics import Q_HOME, WIDE_JOINT_LIMITS
    from catchbot.planning import plan_catch, thesis_plan

    throw = Throw.at_target(0.1, 0.14)
    c = plane_crossing(throw.p_WBall, throw.v_WBall)
    plan = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        thesis_plan(),
        limits=WIDE_JOINT_LIMITS,
    )
    assert ArmClearance().path_clearance(plan.trajectory(), c.time, c.p_WBall, c.v_WBall) < 0.0
    r = run_catch(load_scenario("Thesis"), throw).result
    assert r.verdict == "hit_arm" and r.first_touch == "arm"
    assert r.arm_touch_s < r.impact_time_s and r.held_from_s is not None and r.in_bin
    clean = centre_catch.result  # the defaults at the grid's centre
    assert clean.first_touch in ("palm", "index", "middle", "ring", "little", "thumb")
    assert clean.arm_touch_s is None and clean.catch_clearance_mm >= 10.0
