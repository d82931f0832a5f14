"""The ball's bounce (catchbot/bounce.py): the reference laws against closed forms, the
simulation against the reference as the step shrinks, the rubber ball's numbers against the
issue's bounds for a real ball, and the SDFs as the one source of the contact numbers."""

import math

import numpy as np
import pytest
from helpers import load_study_tool
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from catchbot import bounce
from catchbot.arm_model import model_path
from catchbot.contact import (
    BALL_MASS,
    BALL_RADIUS,
    DIGIT_CORE_RADIUS_M,
    DIGIT_PAD_RADIUS_M,
    MATERIALS,
    MODEL_MATERIALS,
)
from catchbot.diagram import build_catch_diagram
from catchbot.scenario import Scenario, load_scenario


def test_point_law_without_dissipation_is_the_harmonic_half_period():
    k = 1e5
    b = bounce.point_law_bounce(k, 0.0, 5.0)
    assert b.restitution == pytest.approx(1.0, abs=1e-6)
    assert b.contact_time_s == pytest.approx(math.pi * math.sqrt(BALL_MASS / k), rel=1e-4)
    assert b.compression_m == pytest.approx(5.0 * math.sqrt(BALL_MASS / k), rel=1e-4)
    # Hunt-Crossley: more dissipation, less bounce; a faster impact bounces less.
    assert (
        bounce.point_law_bounce(k, 0.2, 5.0).restitution
        < bounce.point_law_bounce(k, 0.1, 5.0).restitution
        < 1.0
    )
    assert (
        bounce.point_law_bounce(k, 0.1, 7.0).restitution
        < bounce.point_law_bounce(k, 0.1, 3.0).restitution
    )


def test_hydroelastic_sphere_force_against_its_integral():
    """F(x) = integral of E (1 - r / R) over the plane cut, by quadrature."""
    E, x = 2e7, 0.004
    h = BALL_RADIUS - x
    a = math.sqrt(BALL_RADIUS**2 - h**2)
    rho = np.linspace(0.0, a, 20001)
    p = E * (1.0 - np.sqrt(h * h + rho * rho) / BALL_RADIUS)
    expected = np.trapezoid(p * 2.0 * np.pi * rho, rho)
    assert bounce.hydroelastic_sphere_force(x, E) == pytest.approx(expected, rel=1e-6)
    assert bounce.hydroelastic_sphere_force(-0.001, E) == 0.0


@pytest.mark.parametrize("speed", [3.0, 5.0, 7.0])
def test_the_rubber_ball_is_a_real_ball_on_a_rigid_surface(speed):
    """The issue's bounds for a solid ball at 5 m/s (restitution 0.55-0.75, contact 1-5 ms,
    compression at most 6 mm), by the law solved without a time step, both contact models."""
    for model in ("point", "hydroelastic"):
        b = bounce.reference_bounce("rigid", model, speed)
        if speed == 5.0:
            assert 0.55 <= b.restitution <= 0.75
            assert 1e-3 <= b.contact_time_s <= 5e-3
            assert b.compression_m <= 6e-3
        assert 0.5 < b.restitution < 0.85


def test_the_pads_lose_what_a_human_finger_pad_loses():
    """Jindrich et al. (J. Biomech. 36, 497, 2003): the fingertip pulp dissipates 81 % of a
    rapid tap's energy, a restitution of sqrt(0.19). The ball on the pads, by the law without a
    time step, at the thesis's throw speed; and the law's loss grows with speed (the tissue's
    hardly does: the limit contact.py states)."""
    at = {v: bounce.reference_bounce("padding", "point", v).restitution for v in (3.0, 5.0, 7.0)}
    assert at[5.0] == pytest.approx(math.sqrt(1.0 - 0.81), abs=0.01)
    assert at[3.0] > at[5.0] + 0.1 > at[7.0] + 0.1


def test_the_simulated_bounce_converges_to_the_law_as_the_step_shrinks():
    """SAP's step removes rebound energy roughly in proportion to the step: the error halves
    with the step (first order) and falls under 0.05 at 25 us on the rigid surface."""
    reference = bounce.reference_bounce("rigid", "point", 5.0).restitution
    errors = [
        reference - bounce.simulate_bounce("rigid", "point", 5.0, h).restitution
        for h in (1e-4, 5e-5, 2.5e-5)
    ]
    assert errors[0] > errors[1] > errors[2] > 0.0
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.3)
    assert errors[2] < 0.05
    # On the pads the contact lasts 9 ms, and 0.25 ms is within 0.05 already.
    pad = bounce.reference_bounce("padding", "point", 5.0)
    simulated = bounce.simulate_bounce("padding", "point", 5.0, 2.5e-4)
    assert abs(simulated.restitution - pad.restitution) < 0.05
    assert simulated.contact_time_s == pytest.approx(pad.contact_time_s, rel=0.1)


def _parsed_properties(filename: str):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), builder)
    Parser(plant).AddModels(model_path(filename))
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    return {
        inspector.GetName(g).split("::")[-1]: inspector.GetProximityProperties(g)
        for g in inspector.GetAllGeometryIds()
        if inspector.GetProximityProperties(g)
    }


def _numbers(props):
    return (
        props.GetProperty("material", "point_contact_stiffness"),
        props.GetProperty("material", "hunt_crossley_dissipation"),
        props.GetPropertyOrDefault("hydroelastic", "hydroelastic_modulus", None),
    )


def test_the_sdfs_carry_the_materials_and_the_diagram_keeps_them():
    """A plain Parser load of sdf/ball.sdf gives the ball the catch diagram has: the diagram
    replaces nothing unless the scenario asks for another material."""
    ball = MATERIALS[MODEL_MATERIALS["ball"]]
    parsed = _parsed_properties("ball.sdf")["ball"]
    assert _numbers(parsed) == (ball.point_stiffness, ball.dissipation, ball.hydroelastic_modulus)
    liner = MATERIALS[MODEL_MATERIALS["bin_liner"]]
    assert _numbers(_parsed_properties("bin.sdf")["liner"])[:2] == (
        liner.point_stiffness,
        liner.dissipation,
    )
    bone, parsed = MATERIALS[MODEL_MATERIALS["digit_bones"]], _parsed_properties("catchbot_arm.sdf")
    for name in ("proximal_bone", "middle_bone", "distal_bone"):
        assert _numbers(parsed[name])[:2] == (bone.point_stiffness, bone.dissipation)
        assert parsed[name].GetProperty("hydroelastic", "resolution_hint") == (bone.resolution_hint)
    for scenario, expected in (
        (Scenario(), ball),
        (load_scenario("Thesis"), MATERIALS["foam_ball"]),
    ):
        built = build_catch_diagram(scenario)
        inspector = built.scene_graph.model_inspector()
        (g,) = built.plant.GetCollisionGeometriesForBody(built.plant.GetBodyByName("ball"))
        assert _numbers(inspector.GetProximityProperties(g)) == (
            expected.point_stiffness,
            expected.dissipation,
            expected.hydroelastic_modulus,
        )
        palm = built.plant.GetBodyByName("palm", built.arm)
        (g,) = built.plant.GetCollisionGeometriesForBody(palm)
        hand = scenario.contact.replaced("hand") or MATERIALS[MODEL_MATERIALS["hand"]]
        assert _numbers(inspector.GetProximityProperties(g))[:2] == (
            hand.point_stiffness,
            hand.dissipation,
        )


def test_the_digit_shape_is_the_models_distal_phalanx():
    """The bounce's digit is the hand's: the middle distal phalanx's pad capsule, and its cored
    digit's bone the phalanx's bone."""
    from pydrake.geometry import Capsule, SceneGraph
    from pydrake.multibody.plant import MultibodyPlant

    plant, scene_graph = MultibodyPlant(0.0), SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    arm = Parser(plant).AddModels(model_path("catchbot_arm.sdf"))[0]
    body = plant.GetBodyByName("middle_distal_phalanx", arm)
    inspector = scene_graph.model_inspector()
    shapes = [inspector.GetShape(g) for g in plant.GetCollisionGeometriesForBody(body)]
    assert len(shapes) == 2 and all(isinstance(s, Capsule) for s in shapes)
    assert [s.radius() for s in shapes] == [DIGIT_PAD_RADIUS_M, DIGIT_CORE_RADIUS_M]
    assert [s.length() for s in shapes] == [bounce.DIGIT_LENGTH_M] * 2


def test_point_contact_does_not_see_the_digits_shape():
    """Drake's point law depends on the penetration alone: on a digit the bounce is the flat
    pad's, to round-off (Hertz has it 14 % longer: hertz_digit_ratio)."""
    slab = bounce.simulate_bounce("padding", "point", 5.0, 0.0, accuracy=1e-5)
    digit = bounce.simulate_bounce("padding", "point", 5.0, 0.0, accuracy=1e-5, shape="digit")
    assert digit.restitution == pytest.approx(slab.restitution, abs=1e-6)
    assert digit.compression_m == pytest.approx(slab.compression_m, abs=1e-6)
    assert bounce.hertz_digit_ratio() == pytest.approx(1.142, abs=1e-3)


def test_a_hydroelastic_digit_of_pad_alone_lets_the_ball_through_and_a_bone_stops_it():
    """The hand's digits are pad all through: a compliant capsule's pressure field peaks at its
    axis (E there), so a 9 mm one cannot stop the ball at 5 m/s and the ball passes through it
    (at 3 m/s it stops, pressed past the axis); the mesh does not change that. Around a rigid
    3.5 mm bone the ball bounces, near point contact's bounce on the same cored digit."""
    for hint in (0.01, 0.0025):
        through = bounce.simulate_bounce(
            "padding", "hydroelastic", 5.0, 0.0, accuracy=1e-5, shape="digit", resolution_hint=hint
        )
        assert through.restitution < 0.0 and through.compression_m > 2 * bounce.BALL_RADIUS
    slow = bounce.simulate_bounce("padding", "hydroelastic", 3.0, 0.0, accuracy=1e-5, shape="digit")
    assert DIGIT_PAD_RADIUS_M < slow.compression_m < 2 * DIGIT_PAD_RADIUS_M
    cored = {
        m: bounce.simulate_bounce("padding", m, 5.0, 0.0, accuracy=1e-5, shape="cored_digit")
        for m in ("point", "hydroelastic")
    }
    for b in cored.values():
        assert 0.3 < b.restitution < 0.6 and b.compression_m < bounce.BALL_RADIUS
    assert abs(cored["point"].restitution - cored["hydroelastic"].restitution) < 0.05


def test_the_digit_calibration_meets_hertzs_ratio():
    """tools/studies/calibrate_digits.py: the pad numbers it finds put each model's digit at Hertz's
    ratio to the flat pad (at 3 m/s): softer than the pads' for point contact (which ignores
    the shape), stiffer for hydroelastic contact (a thin capsule's field is weak)."""

    tool = load_study_tool("calibrate_digits")
    for model, softer in (("point", True), ("hydroelastic", False)):
        value = tool.calibrate(model, 3.0, trials=8)
        flat = bounce.simulate_bounce("padding", model, 3.0, 0.0, accuracy=1e-5)
        digit = tool.digit_compression(model, value, 3.0)
        assert digit == pytest.approx(bounce.hertz_digit_ratio() * flat.compression_m, rel=0.01)
        base = getattr(MATERIALS["padding"], tool.FIELDS[model])
        assert (value < base) == softer
    assert tool.main(["--speed", "6"]) == 2
