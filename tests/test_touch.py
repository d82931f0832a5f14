"""The contact forces on the ball by body and the first touch's bounce (catchbot/touch.py),
against statics and against the palm's restitution measured from the ball's own velocity
(catchbot.experiment.measure_palm_restitution)."""

import numpy as np
import pytest
from helpers import load_study_tool
from pydrake.geometry import TriangleSurfaceMesh
from pydrake.systems.analysis import Simulator

from catchbot.contact import BALL_MASS
from catchbot.experiment import measure_palm_restitution
from catchbot.kinematics import JOINT_NAMES
from catchbot.scenario import load_scenario
from catchbot.scene import build_held_scene
from catchbot.touch import BallContactForces, TouchRecorder, first_bounce

G = 9.81


def _held(model: str):
    scenario = load_scenario("Discrete")
    scenario.contact.model = model
    return scenario, build_held_scene(scenario)


@pytest.mark.parametrize("model", ["point", "hydroelastic"])
def test_the_palm_carries_the_resting_balls_weight(model):
    """The ball laid on the held palm (home pose, palm up): after 1 s the forces on it are its
    weight, upward, all from the palm, in both contact models (a sign or a body mixed up, or a
    contact kind left out, fails)."""
    _, held = _held(model)
    plant = held.scene.plant
    X_WP = plant.GetFrameByName("palm_frame", held.scene.arm).CalcPoseInWorld(held.plant_context)
    assert X_WP.rotation().matrix()[2, 2] > 0.999  # the palm faces up at home
    held.set_ball(X_WP @ np.array([-0.03, 0.0, 0.001]))  # over the palm's middle
    simulator = Simulator(held.diagram, held.context)
    simulator.Initialize()
    simulator.AdvanceTo(1.0)
    ball = plant.GetBodyByName("ball", held.scene.ball)
    forces = BallContactForces(plant, ball)(held.plant_context)
    assert set(forces) == {"palm"}
    np.testing.assert_allclose(forces["palm"], [0.0, 0.0, BALL_MASS * G], atol=0.03 * BALL_MASS * G)


@pytest.mark.parametrize("model", ["point", "hydroelastic"])
def test_the_first_bounce_is_the_palms_restitution(model):
    """The ball thrown at 5 m/s along the normal onto the locked palm, gravity off: the record's
    first bounce (the ball's velocity relative to the palm, at the end of the palm's contact)
    gives the restitution that measure_palm_restitution reads from the ball's own velocity."""
    scenario, held = _held(model)
    plant = held.scene.plant
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    for name in JOINT_NAMES:
        plant.GetJointByName(name, held.scene.arm).Lock(held.plant_context)
    X_WP = plant.GetFrameByName("palm_frame", held.scene.arm).CalcPoseInWorld(held.plant_context)
    held.set_ball(X_WP @ np.array([0.0, 0.0, 0.01]), [0.0, 0.0, -5.0])
    recorder = TouchRecorder(plant, held.scene.ball, held.scene.arm)
    simulator = Simulator(held.diagram, held.context)
    simulator.Initialize()
    for k in range(1, 61):
        simulator.AdvanceTo(k * 1e-3)
        recorder(held.context)
    bounce = first_bounce(recorder.record)
    assert bounce.speed_in == pytest.approx(5.0, abs=1e-6)
    expected = measure_palm_restitution(scenario, speed=5.0)
    assert 0.2 < expected < 0.5
    assert bounce.restitution == pytest.approx(expected, abs=0.01)
    assert 0.005 < bounce.contact_s < 0.02
    assert bounce.peak_palm_force_N > 100.0  # 0.12 kg stopped from 5 m/s in a few ms
    assert bounce.peak_digit is None or bounce.peak_digit_force_N < 0.1 * bounce.peak_palm_force_N


def _bounce_impulses(model: str, slip: float):
    """The ball thrown onto the welded pad at 5 m/s down and `slip` (m/s) along it, under CENIC
    at the default accuracy: (impulse of the whole reported force, of its normal part, and the
    ball's change of momentum), N s, in W."""
    from pydrake.multibody.math import SpatialVelocity
    from pydrake.systems.framework import EventStatus

    from catchbot.bounce import bounce_simulator, cenic_config

    simulator, plant, plant_context, body = bounce_simulator(
        "padding", model, 5.0, 0.0, simulator_config=cenic_config(1e-5)
    )
    v0 = np.array([slip, 0.0, -5.0])
    plant.SetFreeBodySpatialVelocity(plant_context, body, SpatialVelocity(np.zeros(3), v0))
    forces = BallContactForces(plant, body)
    samples = []

    def monitor(context):
        whole, normal = forces(plant_context), forces(plant_context, normal=True)
        samples.append(
            (
                context.get_time(),
                sum(whole.values(), np.zeros(3)),
                sum(normal.values(), np.zeros(3)),
            )
        )
        return EventStatus.Succeeded()

    simulator.Initialize()
    simulator.set_monitor(monitor)
    for k in range(1, 31):  # as simulate_bounce advances it, every 1 ms
        simulator.AdvanceTo(k * 1e-3)
    t = np.array([s[0] for s in samples])
    dt = np.diff(t)[:, None]

    def impulse(f):
        return np.sum(0.5 * (f[1:] + f[:-1]) * dt, axis=0)

    v1 = plant.EvalBodySpatialVelocityInWorld(plant_context, body).translational()
    return (
        impulse(np.array([s[1] for s in samples])),
        impulse(np.array([s[2] for s in samples])),
        BALL_MASS * (v1 - v0),
    )


@pytest.mark.parametrize("model", ["point", "hydroelastic"])
def test_the_normal_forces_are_the_balls_change_of_momentum(model):
    """A bounce with slip under CENIC (gravity off): the normal forces integrate to the ball's
    change of momentum along the normal within 2 %, in both contact models."""
    _, normal, momentum = _bounce_impulses(model, slip=1.0)
    assert momentum[2] > 0.7  # 0.12 kg from -5 m/s to a rebound
    assert normal[2] == pytest.approx(momentum[2], rel=0.02)
    # The pad's normal is z: exactly a point pair's; a hydroelastic surface's centroid moves
    # under the rolling ball, so its centroid-to-centre direction tilts a little.
    assert abs(normal[0]) < (1e-9 if model == "point" else 0.01) * abs(normal[2])


def test_cenic_point_contact_results_misreport_the_friction():
    """A Drake 1.51.1 behaviour the touch tools work around (BallContactForces): under CENIC a
    point contact's reported friction is not the friction applied. With 1 m/s of slip the ball
    reaches rolling, losing 2/7 of its slip (0.034 N s); the reported friction integrates to
    several times that. Hydroelastic contact's reported friction is its momentum's."""
    whole, _, momentum = _bounce_impulses("point", slip=1.0)
    assert momentum[0] == pytest.approx(-2.0 / 7.0 * BALL_MASS * 1.0, rel=0.05)
    assert abs(whole[0]) > 3.0 * abs(momentum[0])
    whole, _, momentum = _bounce_impulses("hydroelastic", slip=1.0)
    assert whole[0] == pytest.approx(momentum[0], rel=0.05)


def test_every_phalanx_has_a_bone_that_contact_digit_bones_can_take_out():
    """The models' digits (sdf/catchbot_arm.sdf): a rigid capsule of DIGIT_CORE_RADIUS_M on each
    phalanx's pad axis and as long, none in the palm, kept out of the arm's own collisions as
    the pads are, colliding with the ball. contact.digit_bones false keeps the bones out of
    every collision (the pads still collide); a value that is not a bool is refused."""
    from pydrake.geometry import Capsule

    from catchbot.arm_model import hand_bodies
    from catchbot.contact import DIGIT_CORE_RADIUS_M

    scenario = load_scenario("Defaults")
    assert scenario.contact.digit_bones is True
    for bad in (0, 1.0, "yes"):
        scenario.contact.digit_bones = bad
        with pytest.raises(ValueError, match="digit_bones"):
            scenario.validate()
    with pytest.raises(Exception, match="digit_core_radius_m"):  # the old field is gone
        load_scenario("Defaults", overrides="{contact: {digit_core_radius_m: 0.0035}}")
    for bones in (True, False):
        scenario.contact.digit_bones = bones
        held = build_held_scene(scenario)
        plant, arm = held.scene.plant, held.scene.arm
        inspector = plant.get_geometry_query_input_port().Eval(held.plant_context).inspector()
        found = []
        for body in hand_bodies(plant, arm):
            shapes = {
                inspector.GetName(g): inspector.GetShape(g)
                for g in plant.GetCollisionGeometriesForBody(body)
            }
            bone = [s for n, s in shapes.items() if n.endswith("_bone")]
            if body.name() == "palm":
                assert not bone
                continue
            pad = [s for n, s in shapes.items() if not n.endswith("_bone")]
            assert len(bone) == 1 and isinstance(bone[0], Capsule) and len(pad) == 1
            assert bone[0].radius() == DIGIT_CORE_RADIUS_M
            assert bone[0].length() == pad[0].length()
            found.append(bone[0])
        assert len(found) == 14
        arm_geometries = [
            g
            for b in plant.GetBodyIndices(arm)
            for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))
        ]
        ball = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("ball", held.scene.ball))[0]
        bones_ = [g for g in arm_geometries if inspector.GetName(g).endswith("_bone")]
        pads = [
            g
            for g in arm_geometries
            if inspector.GetName(g).split("::")[-1] in ("proximal", "middle", "distal")
        ]
        assert len(bones_) == 14 and len(pads) == 14
        for g in bones_:
            assert all(inspector.CollisionFiltered(g, h) for h in arm_geometries if h != g)
            assert inspector.CollisionFiltered(g, ball) is not bones
        assert not any(inspector.CollisionFiltered(g, ball) for g in pads)


def _touch_forces_tool():

    tool = load_study_tool("touch_forces")
    return tool


def test_the_touch_forces_tool_prints_a_catchs_first_touch(tmp_path, capsys):
    """tools/studies/touch_forces.py on the grid's centre throw (the thesis's scenario of the
    defaults, point contact): a table row with its verdict, the catch's own rebound_mm, and a
    palm bounce whose in-speed is the impact speed the catch measured; a bad file exits 2 with a
    message."""
    from catchbot.experiment import Throw, run_catch

    throw = Throw.at_target(0.2, 0.14)
    throws = tmp_path / "throws.csv"
    throws.write_text(
        "test,px,py,pz,vx,vy,vz\n1,"
        + ",".join(f"{v!r}" for v in (*throw.p_WBall, *throw.v_WBall))
        + "\n"
    )
    tool = _touch_forces_tool()
    assert (
        tool.main(
            [str(throws), "--scenario", "Defaults", "--catch-point", "plane", "--contact", "point"]
        )
        == 0
    )
    rows = [r for r in capsys.readouterr().out.splitlines() if r.startswith("| 1 |")]
    assert len(rows) == 1
    cells = [c.strip() for c in rows[0].strip("|").split("|")]
    result = run_catch(load_scenario("Defaults"), throw).result
    assert cells[1:3] == ["point", result.verdict]
    assert float(cells[3]) == pytest.approx(result.rebound_mm, abs=0.051)
    assert float(cells[4]) == pytest.approx(result.impact_speed_m_s, rel=0.05)
    assert 0.1 < float(cells[6]) < 0.6  # e off the palm
    bad = tmp_path / "bad.csv"
    bad.write_text("test,px\n1,0.0\n")
    assert tool.main([str(bad)]) == 2
    assert "touch_forces:" in capsys.readouterr().err


def test_the_digits_override_changes_the_phalanges_pads_only():
    """contact.digits: the phalanges' pads take its numbers over the hand's; the palm and the
    digits' bones keep theirs."""
    scenario = load_scenario(
        "Defaults",
        overrides=("{contact: {digits: {point_stiffness: 1.48e4, hydroelastic_modulus: 9.5e5}}}"),
    )
    held = build_held_scene(scenario)
    plant, arm = held.scene.plant, held.scene.arm
    inspector = plant.get_geometry_query_input_port().Eval(held.plant_context).inspector()

    def numbers(g):
        props = inspector.GetProximityProperties(g)
        modulus = (
            props.GetProperty("hydroelastic", "hydroelastic_modulus")
            if props.HasProperty("hydroelastic", "hydroelastic_modulus")
            else None
        )
        return props.GetProperty("material", "point_contact_stiffness"), modulus

    palm = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("palm", arm))
    assert [numbers(g) for g in palm] == [(2.0e4, 5.0e5)]
    seen = 0
    for digit in held.scene.digits:
        for body in digit.bodies(plant, arm):
            for g in plant.GetCollisionGeometriesForBody(body):
                if inspector.GetName(g).endswith("_bone"):
                    assert numbers(g)[0] == 1.0e7  # the bone's (rigid) material
                    assert isinstance(inspector.maybe_get_hydroelastic_mesh(g), TriangleSurfaceMesh)
                else:
                    assert numbers(g) == (1.48e4, 9.5e5)
                    seen += 1
    assert seen == 14
    with pytest.raises(ValueError, match="contact.digits.point_stiffness"):
        load_scenario("Defaults", overrides="{contact: {digits: {point_stiffness: -1.0}}}")
