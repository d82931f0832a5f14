"""The waist (catchbot.planning.waist, Scenario.waist): the trunk's yaw about the body's midline,
the turned world the planner sees, the plant's joint against the thesis's kinematics turned by
it, the turn's limits, and a catch the turn wins."""

import dataclasses
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import load_study_tool
from pydrake.multibody.tree import MultibodyForces

from catchbot.arm_model import load_hand, set_hand, waist_axis_x
from catchbot.ballistics import plane_crossing, thesis_throw
from catchbot.contract import NO_CATCH, PlanRecord
from catchbot.dynamics import ArmDynamics
from catchbot.experiment import Throw, run_catch
from catchbot.kinematics import JOINT_NAMES, Q_HOME, R_W_T, forward_kinematics
from catchbot.planning import PlanConfig, plan_catch
from catchbot.planning.waist import TORQUE_SHARE, WaistConfig, WaistDrive, yaw_at
from catchbot.prediction import PredictedCatch, PredictedPath
from catchbot.scenario import load_scenario
from catchbot.scene import build_station, waist_drive
from catchbot.systems import ArmFeedforward
from catchbot.yaw import turn_points, turn_points_by, turn_vectors

WAIST = "{waist: {limit_deg: 40}}"


def test_the_waists_axis_is_the_bodys_midline():
    """The SDF's waist frame is half the biacromial breadth medial of the shoulder, where the
    body's generator puts the midline."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools" / "models"))
    from body_model import body_dimensions

    assert waist_axis_x() == pytest.approx(body_dimensions()["midline_x"], abs=1e-9)
    assert -0.25 < waist_axis_x() < -0.15


def test_a_turn_keeps_the_height_and_the_distance_to_the_axis_and_undoes():
    rng = np.random.default_rng(3)
    p = rng.normal(size=(20, 3))
    ax = waist_axis_x()
    q = turn_points(p, 0.7, ax)
    r = lambda x: np.hypot(x[:, 0] - ax, x[:, 1])  # noqa: E731
    np.testing.assert_allclose(q[:, 2], p[:, 2])
    np.testing.assert_allclose(r(q), r(p))
    np.testing.assert_allclose(turn_points(q, -0.7, ax), p, atol=1e-12)
    assert not np.allclose(q, p)  # (a turn moves them)
    yaws = rng.uniform(-1, 1, 20)
    each = np.array([turn_points(pk, y, ax) for pk, y in zip(p, yaws)])
    np.testing.assert_allclose(turn_points_by(p, yaws, ax), each, atol=1e-12)
    assert turn_points_by(p, np.zeros(20), ax) is p  # no turn: the same floats


def test_the_turned_path_is_the_path_turned_with_drag():
    """Integrating the turned start flies the turned path (gravity is along the axis, drag the
    same in every direction): an independent check of the planner's turned world."""
    path = PredictedPath(0.1, np.array([0.3, 3.5, 0.2, -0.5, -7.0, 3.0]), k=0.02)
    catch = PredictedCatch(0.5, *[a[0] for a in path.states([0.5])], path=path)
    yaw = math.radians(30)
    turned = catch.turned(yaw, waist_axis_x())
    times = [0.2, 0.35, 0.5]
    p, v = path.states(times)
    p_t, v_t = turned.path.states(times)
    np.testing.assert_allclose(p_t, turn_points(p, -yaw, waist_axis_x()), atol=1e-9)
    np.testing.assert_allclose(v_t, turn_vectors(v, -yaw), atol=1e-9)
    np.testing.assert_allclose(turned.p_W, p_t[-1], atol=1e-9)
    assert catch.turned(0.0, waist_axis_x()) is catch


def test_the_plants_waist_turns_the_thesis_arm_about_the_midline():
    """Drake's palm pose with the waist at a yaw is the thesis's FK turned by it (and not by
    the opposite yaw: the negative control)."""
    _, scene = build_station(load_scenario(overrides=WAIST))
    plant = scene.plant
    context = plant.CreateDefaultContext()
    q = np.array([0.3, -0.4, 0.2, 1.1, -0.3, 0.5])
    for name, angle in zip(JOINT_NAMES, q):
        plant.GetJointByName(name, scene.arm).set_angle(context, angle)
    yaw = math.radians(25)
    plant.GetJointByName("waist_yaw").set_angle(context, yaw)
    palm = plant.GetFrameByName("palm_frame", scene.arm)
    p_drake = palm.CalcPoseInWorld(context).translation()
    p_thesis = R_W_T @ forward_kinematics(q)[:3, 3]
    np.testing.assert_allclose(p_drake, turn_points(p_thesis, yaw, waist_axis_x()), atol=1e-9)
    assert np.linalg.norm(p_drake - turn_points(p_thesis, -yaw, waist_axis_x())) > 0.05


@pytest.mark.parametrize(
    "overrides", ["{waist: {limit_deg: 0}}", "{waist: {limit_deg: 40}, throw: {enabled: true}}"]
)
def test_without_a_waist_or_with_a_throw_the_body_is_welded(overrides):
    scenario = load_scenario(overrides=overrides)
    _, scene = build_station(scenario)
    assert not scenario.has_waist
    assert not scene.plant.HasJointNamed("waist_yaw")
    if scene.body is not None:
        assert scene.plant.num_actuators(scene.body) == 0


def test_the_station_exports_the_waists_ports_where_it_has_one():
    """A user's own controller gets the waist's command and state; without a waist there are
    none (its PD would otherwise be left without a command)."""
    station, scene = build_station(load_scenario())
    assert scene.has_waist
    assert station.HasInputPort("body.desired_state") and station.HasOutputPort("body.state")
    station, scene = build_station(load_scenario("NoWaist"))
    assert not scene.has_waist and not station.HasInputPort("body.desired_state")


def test_no_body_no_waist():
    scenario = load_scenario("NoBody", overrides=WAIST)
    assert not scenario.has_waist
    assert waist_drive(build_station(scenario)[1], scenario, True) is None


def test_a_turn_keeps_within_the_waists_torque_and_ends_before_the_catch():
    _, scene = build_station(load_scenario(overrides=WAIST))
    drive = waist_drive(scene, load_scenario(overrides=WAIST), True)
    assert 0.5 < drive.inertia < 3.0  # kg m^2: the trunk and the arm about the midline
    yaw = math.radians(40)
    fastest = drive.turn_time(yaw)
    assert drive.turn(0.1, yaw, 0.1 + fastest) is None  # no time left to settle
    turn = drive.turn(0.1, yaw, 0.1 + fastest + drive.config.settle_s + 1e-6)
    motion = turn.motion(0.8, 1.2)
    times = np.linspace(0.1, turn.turned_by, 400)
    accel = np.array([motion.EvalDerivative(t, 2)[0, 0] for t in times])
    peak = drive.inertia * np.max(np.abs(accel))
    assert peak <= TORQUE_SHARE * drive.config.effort_limit * 1.001
    assert peak > 0.9 * TORQUE_SHARE * drive.config.effort_limit  # the fastest: at the bound
    assert motion.value(turn.turned_by)[0, 0] == pytest.approx(yaw)
    assert motion.value(1.2)[0, 0] == pytest.approx(0.0)  # back for the drop


def test_the_turning_arms_torques_are_those_of_the_simulated_plant():
    """ArmDynamics(waist=True), the feedforward's model of a turned catch, against the plant
    the run simulates (the station's, the trunk on its waist joint): at a state with the trunk
    turning, its inverse dynamics gives the same arm torques. The welded arm's
    torques miss the turn's share by newton metres (the negative control), and with the trunk
    still the two models agree to the last digit."""
    scenario = load_scenario(overrides=WAIST)
    _, scene = build_station(scenario)
    plant, arm = scene.plant, scene.arm
    context = plant.CreateDefaultContext()
    set_hand(plant, context, arm, load_hand(), closed=False)
    rng = np.random.default_rng(3)
    q, v, a = Q_HOME + rng.uniform(-0.4, 0.4, 6), rng.uniform(-2, 2, 6), rng.uniform(-20, 20, 6)
    yaw = np.array([0.3, 1.5, 25.0])  # rad, rad/s, rad/s^2
    joints = [plant.GetJointByName(n, arm) for n in JOINT_NAMES]
    waist = plant.GetJointByName("waist_yaw")
    vdot = np.zeros(plant.num_velocities())
    for joint, qi, vi, ai in zip(joints, q, v, a):
        joint.set_angle(context, qi)
        joint.set_angular_rate(context, vi)
        vdot[joint.velocity_start()] = ai
    waist.set_angle(context, yaw[0])
    waist.set_angular_rate(context, yaw[1])
    vdot[waist.velocity_start()] = yaw[2]
    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(context, forces)
    tau = plant.CalcInverseDynamics(context, vdot, forces)
    simulated = tau[[j.velocity_start() for j in joints]]
    turning, welded = ArmDynamics(waist=True), ArmDynamics()
    np.testing.assert_allclose(turning.torques(q, v, a, yaw)[0], simulated, atol=1e-9)
    assert np.abs(welded.torques(q, v, a)[0] - simulated).max() > 1.0  # N m
    np.testing.assert_array_equal(turning.torques(q, v, a), welded.torques(q, v, a))


def test_the_feedforward_counts_the_turn_only_for_a_plan_that_turns():
    """ArmFeedforward with a waist: a plan with a waist motion gets the turning arm's torques
    at the motion's yaw, rate and acceleration; a plan without one, and every plan without a
    waist, the welded arm's."""
    c = plane_crossing(*thesis_throw(0.2, 0.14))
    plan = plan_catch(Q_HOME, 0.0, PredictedCatch.from_crossing(c), PlanConfig())
    q_of_t = plan.trajectory()
    record = PlanRecord(NO_CATCH, NO_CATCH, plan, 0.0, q_of_t)
    drive = WaistDrive(WaistConfig(limit_deg=40), waist_axis_x(), 1.3, True)
    turn = drive.turn(0.0, math.radians(30), 0.5)
    turned = dataclasses.replace(record, waist_turn=turn, waist=turn.motion(0.8, 1.2))
    t = 0.5 * turn.turned_by  # turning fastest
    q, v, a = (q_of_t.EvalDerivative(t, k).ravel() for k in range(3))
    yaw = yaw_at(turned.waist, t)
    assert abs(yaw[1]) > 1.0  # rad/s

    def output(waist, record):
        system = ArmFeedforward(Q_HOME, JOINT_NAMES, waist=waist)
        context = system.CreateDefaultContext()
        system.GetInputPort("plan").FixValue(context, record)
        context.SetTime(t)
        return system.GetOutputPort("actuation").Eval(context)

    turning, welded = ArmDynamics(waist=True), ArmDynamics()
    np.testing.assert_allclose(output(True, turned), turning.torques(q, v, a, yaw)[0])
    np.testing.assert_allclose(output(True, record), welded.torques(q, v, a)[0])
    np.testing.assert_allclose(output(False, turned), welded.torques(q, v, a)[0])
    assert np.abs(output(True, turned) - output(False, turned)).max() > 0.1  # N m


def test_the_yaw_is_still_outside_its_motion():
    """yaw_at: the motion's yaw and its derivatives inside its times; outside them the yaw
    held and the rate and acceleration 0 (a cubic from rest ends with an acceleration)."""
    drive = WaistDrive(WaistConfig(limit_deg=40), waist_axis_x(), 1.3, True)
    motion = drive.turn(0.1, 0.5, 0.6).motion(0.8, 1.0)
    inside = yaw_at(motion, 0.2)
    np.testing.assert_allclose(inside, [motion.EvalDerivative(0.2, k)[0, 0] for k in range(3)])
    assert abs(motion.EvalDerivative(1.0, 2)[0, 0]) > 1.0
    np.testing.assert_array_equal(yaw_at(motion, 1.5), [motion.value(1.0)[0, 0], 0.0, 0.0])
    np.testing.assert_array_equal(yaw_at(motion, 0.0), [0.0, 0.0, 0.0])


def test_the_folded_command_gives_the_pds_torque():
    """On a continuous plant the command folds the velocity and the feedforward into the
    position: Kp (q_cmd - q) - Kd v equals Kp (q_d - q) + Kd (v_d - v) + I a at any (q, v)."""
    cfg = WaistConfig(limit_deg=40)
    drive = WaistDrive(cfg, waist_axis_x(), 1.3, True)
    motion = drive.turn(0.0, 0.5, 0.6).motion(0.8, 1.0)
    t, q, v = 0.2, 0.1, 0.4
    cmd = drive.desired_state(motion, t)
    qd, vd, a = (motion.EvalDerivative(t, k)[0, 0] for k in range(3))
    want = cfg.kp * (qd - q) + cfg.kd * (vd - v) + 1.3 * a
    assert cmd[1] == 0.0
    assert cfg.kp * (cmd[0] - q) - cfg.kd * v == pytest.approx(want)


@pytest.mark.parametrize(
    "overrides, message",
    [
        ("{waist: {limit_deg: 90}}", "waist.limit_deg is 90.0; it must be in [0, 60]"),
        ("{waist: {limit_deg: 40, kp: 0}}", "waist.kp is 0.0; it must be in (0, 1e+06]"),
    ],
)
def test_a_bad_waist_is_refused_naming_the_range(overrides, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        load_scenario(overrides=overrides)


#: From the body map's lost throws (docs/region_body/lost61.csv, test 169, 8.5 m/s: dropped,
#: the palm 93 deg off facing the ball; with the waist, caught after a 20 deg turn).
THROW_169 = Throw(
    [-0.6564445668565724, 3.5401546035407776, -0.1636892906445685],
    [0.7851804792860652, -7.689826035542587, 3.5108276140996786],
)


def test_a_turn_of_the_waist_catches_a_ball_the_arm_alone_loses():
    """With the waist the ball is caught after a 20 deg turn, the waist on its planned yaw within
    0.3 deg all the way (tools/studies/waist_tracking.py's measure); the same throw with the body
    welded is lost (the negative control)."""
    tool = load_study_tool("waist_tracking")
    turned = tool.track(
        load_scenario("Camera", overrides=PATH + ", waist: {limit_deg: 40}}"), THROW_169
    )
    assert turned["verdict"] == "caught"
    assert turned["turn_deg"] == pytest.approx(20.0)
    assert abs(turned["error_at_catch_deg"]) < 0.1
    assert turned["max_error_before_deg"] < 0.3
    welded = run_catch(
        load_scenario("Camera", overrides=PATH + ", waist: {limit_deg: 0}}"), THROW_169
    )
    assert welded.result.verdict != "caught"
    assert welded.result.waist_yaw_deg == 0.0
    with pytest.raises(SystemExit, match="no waist"):
        tool.track(load_scenario("Camera", overrides=PATH + ", waist: {limit_deg: 0}}"), THROW_169)


PATH = "{plan: {catch_point: path}"
