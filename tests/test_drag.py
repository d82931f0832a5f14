"""Air drag (catchbot.drag) against closed forms and its reference flight, and in a plant."""

import functools
import math

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from catchbot.arm_model import model_path, set_ball
from catchbot.ballistics import thesis_throw
from catchbot.contact import BALL_RADIUS
from catchbot.drag import AirDrag, DragConfig, JointDampingDrag, drag_flight, drag_force
from catchbot.experiment import Throw

MASS = 0.12  # kg, the thesis's ball
AIR = DragConfig(enabled=True)


def test_the_force_is_the_quadratic_law():
    v = np.array([0.0, -3.0, 4.0])  # 5 m/s
    f = drag_force(v, AIR, BALL_RADIUS)
    area = math.pi * BALL_RADIUS**2
    assert np.linalg.norm(f) == pytest.approx(0.5 * 1.204 * 0.47 * area * 25.0, rel=1e-12)
    np.testing.assert_allclose(np.cross(f, v), 0.0, atol=1e-15)
    assert f @ v < 0.0  # against the motion
    np.testing.assert_array_equal(drag_force(np.zeros(3), AIR, BALL_RADIUS), 0.0)


def test_the_reference_flight_is_the_closed_form_without_gravity():
    """Along a line without gravity, v' = -k v^2: v = v0 / (1 + k v0 t), x = ln(1 + k v0 t) / k."""
    k = AIR.k(MASS, BALL_RADIUS)
    t = np.linspace(0.0, 1.0, 11)
    p, v = drag_flight([0, 0, 0], [6.0, 0, 0], t, MASS, BALL_RADIUS, AIR, g=0.0)
    np.testing.assert_allclose(v[:, 0], 6.0 / (1 + k * 6.0 * t), rtol=1e-9)
    np.testing.assert_allclose(p[:, 0], np.log(1 + k * 6.0 * t) / k, rtol=1e-9, atol=1e-12)


def test_drag_lowers_and_slows_the_thesis_throw_at_the_catch_plane():
    """At the thesis's throw (5.2 m/s, 45 deg) the drag costs centimetres by the catch plane:
    a vacuum predictor would miss by more than a ball's radius (the issue's estimate, with
    Cd 0.5: 3-4 cm lower, 7 ms later)."""
    from catchbot.ballistics import plane_crossing
    from catchbot.drag import drag_plane_crossing

    p0, v0 = thesis_throw(0.2, 0.14)
    vacuum = plane_crossing(p0, v0)
    t, p = drag_plane_crossing(p0, v0, MASS, BALL_RADIUS, AIR, 0.35)
    late, low = t - vacuum.time, vacuum.p_WBall[2] - p[2]
    assert 0.003 < late < 0.010 and 0.015 < low < 0.05, (late, low)  # measured 5.5 ms, 2.8 cm


def _ball_in_a_plant(with_drag: bool, time_step=1e-3, hold_period_s=None, tick_s=None):
    """The ball alone in a plant, with AirDrag if asked; tick_s: a periodic event that ends a
    continuous plant's integrator steps there (as the catch's control events do)."""
    builder = DiagramBuilder()
    if tick_s is not None:
        tick = builder.AddSystem(LeafSystem())
        tick.DeclarePeriodicPublishEvent(tick_s, 0.0, lambda context: None)
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step)
    ball = Parser(plant).AddModels(model_path("ball.sdf"))[0]
    plant.Finalize()
    body = plant.GetBodyByName("ball", ball)
    if with_drag:
        drag = builder.AddSystem(AirDrag(body, AIR, BALL_RADIUS, hold_period_s))
        builder.Connect(plant.get_state_output_port(ball), drag.get_input_port())
        builder.Connect(drag.get_output_port(), plant.get_applied_spatial_force_input_port())
    diagram = builder.Build()
    return diagram, plant, ball, body


@pytest.mark.parametrize("with_drag", [True, False])
def test_the_plant_with_air_drag_flies_the_reference_path(with_drag):
    """The discrete plant (1 ms) with AirDrag follows the drag ODE's flight within 0.5 mm over
    the thesis's 0.75 s flight (started half a step behind, as the catch starts it); without
    it (the negative control) the ball is centimetres off."""
    diagram, plant, ball, body = _ball_in_a_plant(with_drag)
    assert body.default_mass() == pytest.approx(MASS)
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    p0, v0 = thesis_throw(0.2, 0.14)
    h = plant.time_step()
    set_ball(plant, plant_context, ball, p0, v0 - 0.5 * h * np.array([0.0, 0.0, -9.81]))
    simulator = Simulator(diagram, context)
    times = np.arange(0.05, 0.76, 0.05)
    reference, _ = drag_flight(p0, v0, times, MASS, BALL_RADIUS, AIR)
    errors = []
    for t, p_ref in zip(times, reference):
        simulator.AdvanceTo(t - 0.5 * h)  # mid-step: the state after round(t / h) steps
        p = plant.EvalBodyPoseInWorld(plant_context, body).translation()
        errors.append(np.linalg.norm(p - p_ref))
    if with_drag:
        assert max(errors) < 5e-4, max(errors)
    else:
        assert errors[-1] > 0.01


@functools.cache  # the same flights serve two tests
def _continuous_flight(with_drag, hold=None, damping=False):
    """The ball's positions every 50 ms over the thesis's 0.75 s flight under CENIC (the
    scenario's simulator config, 1 ms ticks), with AirDrag (held over `hold`, or following
    the state) or, with damping, JointDampingDrag updated once a millisecond; and the diagram."""
    from pydrake.systems.analysis import ApplySimulatorConfig

    from catchbot.scenario import default_simulator_config

    diagram, plant, ball, body = _ball_in_a_plant(with_drag and not damping, 0.0, hold, tick_s=1e-3)
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    set_ball(plant, plant_context, ball, *thesis_throw(0.2, 0.14))
    drag = JointDampingDrag(plant, body, AIR, BALL_RADIUS) if damping else None
    simulator = Simulator(diagram, context)
    ApplySimulatorConfig(default_simulator_config(), simulator)
    out = []
    for k in range(1, 751):
        if drag is not None:
            drag.update(context)
        simulator.AdvanceTo(k * 1e-3)
        if k % 50 == 0:
            out.append(plant.EvalBodyPoseInWorld(plant_context, body).translation())
    return np.array(out), diagram


def test_on_the_continuous_plant_the_drag_is_held_over_each_control_period():
    """Held (CENIC would linearize a force that follows the state at every step), the force
    no longer depends on the state directly, and the ball under CENIC flies within 0.1 mm of
    the same plant with the force following the state, over the thesis's 0.75 s flight; the
    drag itself moves the ball by centimetres."""
    held, diagram = _continuous_flight(True, 1e-3)
    drag = next(s for s in diagram.GetSystems() if isinstance(s, AirDrag))
    assert not drag.HasDirectFeedthrough(0, 0)
    following, _ = _continuous_flight(True, None)
    vacuum, _ = _continuous_flight(False)
    assert np.abs(held - following).max() < 1e-4
    assert np.linalg.norm(held[-1] - vacuum[-1]) > 0.01


def test_the_drag_as_the_floating_joints_damping_flies_as_the_force_does():
    """JointDampingDrag (the catch's continuous plant) against AirDrag following the state on
    the same CENIC plant: within 0.1 mm over the thesis's 0.75 s flight. And what the drag
    moves the ball (the flight less the same plant's vacuum flight, which takes out CENIC's
    own first-order drift under gravity, 1.8 mm by 0.75 s) is the drag ODE's (its flight
    less the parabola) within 0.1 mm, where it is centimetres."""
    from catchbot.ballistics import ballistic_state

    damped, _ = _continuous_flight(True, damping=True)
    following, _ = _continuous_flight(True, None)
    vacuum, _ = _continuous_flight(False)
    times = np.arange(1, 16) * 0.05
    p0, v0 = thesis_throw(0.2, 0.14)
    reference, _ = drag_flight(p0, v0, times, MASS, BALL_RADIUS, AIR)
    parabola = np.array([ballistic_state(p0, v0, t)[0] for t in times])
    assert np.abs(damped - following).max() < 1e-4
    by_drag, by_drag_reference = damped - vacuum, reference - parabola
    assert np.linalg.norm(by_drag - by_drag_reference, axis=1).max() < 1e-4
    assert np.linalg.norm(by_drag_reference[-1]) > 0.01


def test_the_joint_damping_drag_is_the_quadratic_law_at_the_balls_speed():
    """After update() the floating joint's damping is 1/2 rho Cd A |v| on the translational
    velocities and zero on the angular ones, so -c v is drag_force(v)."""
    diagram, plant, ball, body = _ball_in_a_plant(False, 0.0)
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    v = np.array([0.5, -4.0, 3.0])
    set_ball(plant, plant_context, ball, [0.0, 1.0, 0.0], v)
    drag = JointDampingDrag(plant, body, AIR, BALL_RADIUS)
    drag.update(context)
    joint = plant.get_joint(plant.GetJointIndices(ball)[0])
    damping = joint.GetDampingVector(plant_context)
    np.testing.assert_array_equal(damping[:3], 0.0)
    np.testing.assert_allclose(-damping[3:] * v, drag_force(v, AIR, BALL_RADIUS), rtol=1e-12)


def test_the_catch_diagram_applies_drag_only_when_the_scenario_asks():
    from catchbot.diagram import build_catch_diagram
    from catchbot.scenario import load_scenario

    def names(built):
        return {s.get_name() for s in built.diagram.GetSystems()}

    vacuum = build_catch_diagram(load_scenario())
    assert "air_drag" not in names(vacuum) and vacuum.drag_damping is None
    # The continuous plant: the floating joint's damping, no force system (JointDampingDrag).
    air = load_scenario(overrides="{drag: {enabled: true}}")
    built = build_catch_diagram(air)
    assert air.continuous and "air_drag" not in names(built) and built.drag_damping is not None
    assert "air_drag" in names(
        build_catch_diagram(
            load_scenario(overrides="{drag: {enabled: true, on_continuous_plant: applied_force}}")
        )
    )
    assert "air_drag" in names(
        build_catch_diagram(
            load_scenario(overrides="{drag: {enabled: true}, plant: {time_step: 0.001}}")
        )
    )
    with pytest.raises(ValueError, match="drag_coefficient"):
        load_scenario(overrides="{drag: {enabled: true, drag_coefficient: 5}}")
    with pytest.raises(ValueError, match="on_continuous_plant must be"):
        load_scenario(overrides="{drag: {on_continuous_plant: wind}}")


def test_a_catch_in_air_sets_the_drag_from_the_balls_speed_to_its_end(
    camera_catch, camera_drag_trace
):
    """Through a camera's catch in air (simulate_catch's loop), to its end in the bin, the
    ball joint's damping over each control period is 1/2 rho Cd A |v| of the ball's speed at
    the period's start (its steps end on the periods' ticks, so the trace has that speed).
    Damping set only at the throw would keep the throw's speed: the flight's speed varies by
    more than 5 %, and the ball's is under half of it at the end."""
    from catchbot.scenario import load_scenario

    scenario = load_scenario("Camera")
    period, c = scenario.control_period_s, scenario.drag.damping(BALL_RADIUS)  # N s^2/m^2
    t, damping, v = camera_drag_trace[:, 0], camera_drag_trace[:, 1:4], camera_drag_trace[:, 4:]
    speed = np.linalg.norm(v, axis=1)
    np.testing.assert_array_equal(damping[:, 0], damping[:, 1])
    np.testing.assert_array_equal(damping[:, 0], damping[:, 2])
    at_tick = {
        int(round(x / period)): i
        for i, x in enumerate(t)
        if abs(x / period - round(x / period)) < 1e-6
    }
    speed_at_tick = {
        0: np.linalg.norm(Throw.at_target(0.2, 0.14).v_WBall),
        **{k: speed[i] for k, i in at_tick.items()},
    }
    started = np.ceil(t / period - 1e-6).astype(int) - 1  # the tick each step's period began
    expected = np.array([speed_at_tick.get(k, np.nan) for k in started])
    assert np.isfinite(expected).mean() > 0.99 and t[-1] > 1.5  # the whole catch, to the bin
    known = np.isfinite(expected)
    np.testing.assert_allclose(damping[known, 0], c * expected[known], rtol=1e-9)
    flight = t < camera_catch.result.impact_time_s
    assert np.ptp(speed[flight]) > 0.05 * speed[flight].max()
    assert camera_catch.result.verdict == "caught" and speed[-1] < 0.5 * speed[0]


def test_advance_to_sets_the_drag_from_the_balls_speed_where_a_plain_advance_does_not():
    """CatchDiagram.advance_to, from any start time, leaves the ball joint's damping at
    1/2 rho Cd A |v| of the ball's speed at the last control tick; a plain AdvanceTo (the
    negative control) leaves it at the throw's speed, which by 0.3 s is more than 5 % off."""
    from catchbot.experiment import cached_catch_diagram, new_simulator
    from catchbot.scenario import load_scenario

    scenario = load_scenario("Camera")
    built = cached_catch_diagram(scenario)
    throw = Throw.at_target(0.2, 0.14)
    c = scenario.drag.damping(BALL_RADIUS)

    def damping_and_speed(advance):
        context = built.new_context(scenario.random_seed)
        simulator = new_simulator(built.diagram, scenario, context)
        built.set_initial_state(context, throw.p_WBall, throw.v_WBall)
        simulator.Initialize()
        advance(simulator, 0.1)
        advance(simulator, 0.3)  # resumed where the last call stopped
        plant_context = built.plant.GetMyContextFromRoot(context)
        joint = built.plant.get_joint(built.plant.GetJointIndices(built.ball)[0])
        v = built.plant.EvalBodySpatialVelocityInWorld(
            plant_context, built.plant.GetBodyByName("ball", built.ball)
        ).translational()
        assert context.get_time() == pytest.approx(0.3, abs=1e-12)
        return joint.GetDampingVector(plant_context)[3:], float(np.linalg.norm(v))

    damping, speed = damping_and_speed(built.advance_to)
    np.testing.assert_allclose(damping, c * speed, rtol=1e-9)
    plain, speed = damping_and_speed(lambda simulator, t: simulator.AdvanceTo(t))
    speed0 = float(np.linalg.norm(throw.v_WBall))
    np.testing.assert_allclose(plain, c * speed0, rtol=1e-9)
    assert abs(speed - speed0) > 0.05 * speed0
