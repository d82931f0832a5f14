"""The contact configuration: its validation, its properties and its YAML form. (The
restitution it gives on the palm is measured in tests/test_diagram.py.)"""

import pytest
from pydrake.multibody.plant import MultibodyPlantConfig

from catchbot.contact import (
    DISCRETE_CONTACT_APPROXIMATION,
    MATERIALS,
    MODEL_MATERIALS,
    ContactConfig,
    MaterialOverride,
    make_plant_config,
)


def test_drake_default_contact_approximation_is_sap_based():
    # Plant PD actuators and coupler constraints need SAP; "lagged" is SAP.
    assert MultibodyPlantConfig().discrete_contact_approximation == "lagged"
    assert DISCRETE_CONTACT_APPROXIMATION == "lagged"
    plant_config = make_plant_config(ContactConfig(model="hydroelastic"), time_step=1e-3)
    assert plant_config.contact_model == "hydroelastic_with_fallback"
    assert make_plant_config(ContactConfig(model="point"), 1e-3).contact_model == "point"


def test_validate_accepts_defaults():
    ContactConfig().validate()
    ContactConfig(model="point").validate()


def test_validate_rejects_bad_model_name():
    with pytest.raises(ValueError, match=r"model.*'hydro'.*allowed"):
        ContactConfig(model="hydro").validate()


def test_validate_rejects_non_positive_stiffness_and_unknown_materials():
    config = ContactConfig(ball=MaterialOverride(point_stiffness=0.0))
    with pytest.raises(ValueError, match="ball.point_stiffness"):
        config.validate()
    with pytest.raises(ValueError, match="hand_material.*allowed"):
        ContactConfig(hand_material="cork").validate()


def test_properties_carry_the_materials_values():
    ball = MATERIALS["rubber_ball"].proximity_properties()
    assert ball.GetProperty("material", "point_contact_stiffness") == 1.3e5
    assert ball.GetProperty("hydroelastic", "hydroelastic_modulus") == 2.0e7
    rigid = MATERIALS["rigid"].proximity_properties()
    assert rigid.HasProperty("hydroelastic", "compliance_type")
    assert not rigid.HasProperty("hydroelastic", "hydroelastic_modulus")


def test_a_scenario_replaces_a_material_only_when_it_says_so():
    assert ContactConfig().replaced("ball") is None and ContactConfig().replaced("hand") is None
    physical = ContactConfig(ball_material="rubber_ball", hand_material="padding")
    assert physical.replaced("ball") == MATERIALS["rubber_ball"]
    assert physical.replaced("hand") == MATERIALS["padding"]
    stiffer = ContactConfig(ball=MaterialOverride(point_stiffness=3e5)).replaced("ball")
    assert stiffer.point_stiffness == 3e5
    assert stiffer.dissipation == MATERIALS[MODEL_MATERIALS["ball"]].dissipation


def test_loads_from_yaml_and_rejects_typos():
    # Guards against `from __future__ import annotations` in contact.py,
    # which yaml_load_typed cannot read.
    from pydrake.common.yaml import yaml_load_typed

    config = yaml_load_typed(
        schema=ContactConfig, data="{model: point, ball: {point_stiffness: 8000}}"
    )
    assert config.model == "point" and config.ball.point_stiffness == 8000.0
    with pytest.raises(RuntimeError, match="unknown"):
        yaml_load_typed(schema=ContactConfig, data="{modle: point}")


def test_a_scenario_sets_the_hydroelastic_meshes_resolution_and_only_within_its_range():
    """contact.hand.resolution_hint remeshes the hand's pads: at the models' 10 mm a digit's
    9 mm capsule is a pentagonal prism (docs/convergence_map.md), at 2.5 mm it has 22 sides;
    the ball keeps its mesh. Out of range is an error that names the range."""
    import numpy as np
    from pydrake.geometry import Role

    from catchbot.diagram import build_catch_diagram
    from catchbot.scenario import load_scenario

    def meshes(overrides):
        built = build_catch_diagram(load_scenario(overrides=overrides))
        inspector = built.scene_graph.model_inspector()
        out = {}
        for g in inspector.GetAllGeometryIds(Role.kProximity):
            name = inspector.GetName(g)
            mesh = inspector.maybe_get_hydroelastic_mesh(g)
            if name in ("catchbot_arm::proximal", "ball::ball"):
                V = np.array([mesh.vertex(i) for i in range(mesh.num_vertices())])
                out.setdefault(name, (mesh.num_elements(), V))
        return out

    models = meshes("{contact: {model: hydroelastic}}")
    fine = meshes("{contact: {model: hydroelastic, hand: {resolution_hint: 0.0025}}}")

    def sides(V):  # the capsule's cross-section: vertices on its cylinder, by angle
        r = np.hypot(V[:, 0], V[:, 1])
        ring = V[r > 0.99 * r.max()]
        return len(np.unique(np.round(np.degrees(np.arctan2(ring[:, 1], ring[:, 0])), 3)))

    assert sides(models["catchbot_arm::proximal"][1]) == 5
    assert sides(fine["catchbot_arm::proximal"][1]) == 22
    assert fine["ball::ball"][0] == models["ball::ball"][0]
    with pytest.raises(ValueError, match=r"hand.resolution_hint.*\[0.001, 0.05\] m"):
        ContactConfig(hand=MaterialOverride(resolution_hint=1e-4)).validate()
