"""The contact configuration: its validation, its properties and its YAML form. (The
restitution it gives on the palm is measured in tests/test_diagram.py.)"""

import dataclasses

import pytest
from pydrake.multibody.plant import MultibodyPlantConfig

from catchbot.contact import (
    DISCRETE_CONTACT_APPROXIMATION,
    ContactConfig,
    ball_proximity_properties,
    make_plant_config,
    surface_proximity_properties,
)


def test_drake_default_contact_approximation_is_sap_based():
    # Plant PD actuators and coupler constraints need SAP; "lagged" is SAP.
    assert MultibodyPlantConfig().discrete_contact_approximation == "lagged"
    assert DISCRETE_CONTACT_APPROXIMATION == "lagged"
    plant_config = make_plant_config(ContactConfig(model="hydroelastic"), time_step=1e-3)
    assert plant_config.contact_model == "hydroelastic_with_fallback"
    assert make_plant_config(
        ContactConfig(model="point"), 1e-3).contact_model == "point"


def test_validate_accepts_defaults():
    ContactConfig().validate()
    ContactConfig(model="point").validate()


def test_validate_rejects_bad_model_name():
    with pytest.raises(ValueError, match=r"model.*'hydro'.*allowed"):
        ContactConfig(model="hydro").validate()


def test_validate_rejects_non_positive_stiffness():
    config = dataclasses.replace(ContactConfig(), ball_point_stiffness=0.0)
    with pytest.raises(ValueError, match="ball_point_stiffness"):
        config.validate()


def test_properties_carry_the_configured_values():
    config = ContactConfig()
    ball = ball_proximity_properties(config)
    assert ball.GetProperty("material", "point_contact_stiffness") == \
        config.ball_point_stiffness
    assert ball.GetProperty("hydroelastic", "hydroelastic_modulus") == \
        config.ball_hydroelastic_modulus
    surface = surface_proximity_properties(config)
    assert surface.HasProperty("hydroelastic", "compliance_type")
    assert not surface.HasProperty("hydroelastic", "hydroelastic_modulus")


def test_loads_from_yaml_and_rejects_typos():
    # Guards against `from __future__ import annotations` in contact.py,
    # which yaml_load_typed cannot read.
    from pydrake.common.yaml import yaml_load_typed

    config = yaml_load_typed(
        schema=ContactConfig, data="{model: point, ball_point_stiffness: 8000}")
    assert config.model == "point" and config.ball_point_stiffness == 8000.0
    with pytest.raises(RuntimeError, match="unknown"):
        yaml_load_typed(schema=ContactConfig, data="{modle: point}")
