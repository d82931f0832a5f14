"""Contact parameters for the ball against the hand, palm and bin.

The numbers in `ContactConfig` were chosen by measurement (see
`measure_restitution`), not taken from Drake's defaults: with the defaults,
under SAP a 0.12 kg ball thrown at 5 m/s onto a welded box sticks
(restitution about 0.004).

What limits the choice: Drake's discrete solver (SAP, used by every
`discrete_contact_approximation` except "tamsi") treats contact implicitly,
so the time step itself removes energy, the more so the stiffer the
contact is compared with the step (velocity loss grows with
sqrt(k/m) * time_step). A stiff "hard ball" contact (k ~ 1e5 N/m or more)
therefore bounces at 0.4 with a 1 ms step and 0.9 with 0.1 ms, and in the
near-rigid range (k >~ 5e5 N/m) the result even depends on where between
two steps the impact falls. The only way found to make the restitution
nearly independent of the step between 1 ms and 0.25 ms is a soft contact
(contact lasting ~15-20 ms) whose loss comes mostly from Hunt-Crossley
dissipation. The price is deep transient penetration at impact (about
15-16 mm point, 16-17 mm hydroelastic at 5 m/s for a 25 mm radius ball),
while the static sag of a resting ball stays small (mg/k ~ 0.2 mm). The
palm and bin collision geometry must therefore be thick (>= ~5 cm below
the contact face), or a fast ball is pushed out through the far side. With
these numbers a hydroelastic ball goes through a 10 cm box at 9 m/s with a
0.25 ms step (10 m/s with 0.5 ms); up to 8 m/s it bounces at every step.

Measured (normal impact on a welded box, gap 2 mm, drake 1.51.1,
"lagged"):

    model          speed   COR @ 1 ms   COR @ 0.25 ms   (0.1 ms)
    point          5 m/s   0.443        0.516           0.534
    hydroelastic   5 m/s   0.422        0.510           0.532
    point          3 m/s   0.516        0.627           0.654
    point          7 m/s   0.386        0.436           0.448
    hydroelastic   7 m/s   0.366        0.432           0.447

Restitution falls with impact speed, as with Hunt-Crossley (and real balls).
Where between two steps the impact falls changes the 1 ms COR by ~0.015.
Rejected (measured): stiffer contact (k >= 1e5 N/m, E >= 1e7 Pa) with any
dissipation, a hydroelastic "margin", and the "sap" approximation with a
relaxation time -- all keep the step dependence.

The hand/palm/bin side is modelled as rigid hydroelastic with a point
stiffness far above the ball's: the ball is then the only compliant member
of every ball contact, so the ball's numbers alone set the bounce (Drake
combines point stiffnesses in series and weights each dissipation by the
other body's stiffness; a rigid hydroelastic body contributes no
compliance). Making the palm compliant as well would add a second set of
numbers that all interact, and would need compliant meshes for the hand.
"""

import math
from dataclasses import dataclass

from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    DiscreteContactApproximation,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

BALL_MASS = 0.12  # kg
BALL_RADIUS = 0.025  # m (50 mm diameter)

# Our names for the contact models -> MultibodyPlantConfig.contact_model.
CONTACT_MODELS = {
    "hydroelastic": "hydroelastic_with_fallback",
    "point": "point",
}

# Drake 1.51.1's default discrete_contact_approximation; it is SAP-based,
# which plant-internal PD actuators and coupler constraints need.
DISCRETE_CONTACT_APPROXIMATION = "lagged"


@dataclass
class ContactConfig:
    """Contact model and ball/hand contact parameters.

    Not `frozen=True` because `pydrake.common.yaml.yaml_load_typed` fills
    fields by assignment (a frozen dataclass raises FrozenInstanceError);
    treat instances as read-only and use `dataclasses.replace`. (This module
    must not use `from __future__ import annotations`: yaml_load_typed
    cannot read string annotations.)
    """

    # "point" (penalty contact, as the thesis's simulator; the default: the faster of the two)
    # or "hydroelastic" (Drake "hydroelastic_with_fallback": compliant ball, rigid hand).
    model: str = "point"

    # N/m; ball point-contact stiffness. Soft enough that a 1 ms step resolves
    # the ~16 ms impact, so the bounce barely depends on the step.
    ball_point_stiffness: float = 6.0e3
    # s/m; Hunt-Crossley dissipation of the ball (both models). Sets the
    # restitution at 5 m/s together with the stiffness/modulus; measured against
    # the arm's palm (tests/test_diagram.py): point 0.42 / 0.51, hydroelastic
    # 0.44 / 0.53 at 1 ms / 0.25 ms.
    ball_dissipation: float = 0.22
    # Pa; hydroelastic modulus of the compliant ball. Chosen, like the point
    # stiffness, to give the same bounce at 1 ms and 0.25 ms steps.
    ball_hydroelastic_modulus: float = 2.5e5
    # m; mesh edge length for the compliant ball. 0.01 gives the same COR as
    # 0.0075 within 0.001; 0.02 let a 7 m/s ball pass through the box.
    ball_resolution_hint: float = 0.01
    # 1 (dimensionless); Coulomb friction of the ball (static = dynamic).
    ball_friction: float = 0.3

    # N/m; point stiffness of hand/palm/bin, >1000x the ball's so the ball
    # alone sets the bounce; surface-surface contacts are then near-rigid.
    surface_point_stiffness: float = 1.0e7
    # s/m; Hunt-Crossley dissipation of hand/palm/bin. Weighted by the ball's
    # tiny relative stiffness in ball contacts, so it matters only between
    # surfaces, which are near-rigid under SAP anyway.
    surface_dissipation: float = 0.5
    # m; resolution hint for rigid hydroelastic surfaces that need
    # tessellation (spheres, cylinders, capsules); ignored for boxes/meshes.
    surface_resolution_hint: float = 0.01
    # 1 (dimensionless); Coulomb friction of hand/palm/bin. Drake combines
    # friction as 2*mu1*mu2/(mu1+mu2), so 0.3 with the ball's 0.3 gives 0.3.
    surface_friction: float = 0.3

    def validate(self) -> None:
        """Raises ValueError naming the bad field and what is allowed."""
        if self.model not in CONTACT_MODELS:
            raise ValueError(
                f"ContactConfig.model is {self.model!r}; allowed values are "
                f"{sorted(CONTACT_MODELS)}")
        positive = ("ball_point_stiffness", "ball_hydroelastic_modulus",
                    "ball_resolution_hint", "surface_point_stiffness",
                    "surface_resolution_hint")
        non_negative = ("ball_dissipation", "ball_friction",
                        "surface_dissipation", "surface_friction")
        for name in positive + non_negative:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(
                    f"ContactConfig.{name} is {value!r}; it must be a finite "
                    f"number")
            if name in positive and value <= 0:
                raise ValueError(
                    f"ContactConfig.{name} is {value!r}; it must be > 0")
            if name in non_negative and value < 0:
                raise ValueError(
                    f"ContactConfig.{name} is {value!r}; it must be >= 0")

    def drake_contact_model(self) -> str:
        """The MultibodyPlantConfig.contact_model string for `model`."""
        self.validate()
        return CONTACT_MODELS[self.model]


def make_plant_config(config: ContactConfig,
                      time_step: float) -> MultibodyPlantConfig:
    """A MultibodyPlantConfig with the contact model of `config` and the
    SAP-based default discrete contact approximation."""
    return MultibodyPlantConfig(
        time_step=time_step,
        contact_model=config.drake_contact_model(),
        discrete_contact_approximation=DISCRETE_CONTACT_APPROXIMATION)


def ball_proximity_properties(config: ContactConfig) -> ProximityProperties:
    """Properties for the ball's collision sphere: point-contact material
    plus a compliant hydroelastic representation (used only when the plant's
    contact model is hydroelastic)."""
    config.validate()
    props = ProximityProperties()
    AddContactMaterial(
        dissipation=config.ball_dissipation,
        point_stiffness=config.ball_point_stiffness,
        friction=CoulombFriction(config.ball_friction, config.ball_friction),
        properties=props)
    AddCompliantHydroelasticProperties(
        resolution_hint=config.ball_resolution_hint,
        hydroelastic_modulus=config.ball_hydroelastic_modulus,
        properties=props)
    return props


def surface_proximity_properties(config: ContactConfig) -> ProximityProperties:
    """Properties for hand, palm, finger and bin collision geometry: a stiff
    point-contact material and a rigid hydroelastic representation."""
    config.validate()
    props = ProximityProperties()
    AddContactMaterial(
        dissipation=config.surface_dissipation,
        point_stiffness=config.surface_point_stiffness,
        friction=CoulombFriction(config.surface_friction,
                                 config.surface_friction),
        properties=props)
    AddRigidHydroelasticProperties(
        resolution_hint=config.surface_resolution_hint, properties=props)
    return props


def add_contact_properties(config: ContactConfig,
                           role: str) -> ProximityProperties:
    """ProximityProperties for `role` "ball" or "surface" (hand/palm/bin)."""
    if role == "ball":
        return ball_proximity_properties(config)
    if role == "surface":
        return surface_proximity_properties(config)
    raise ValueError(
        f"add_contact_properties: role is {role!r}; allowed are 'ball' and "
        f"'surface'")


def measure_restitution(config: ContactConfig, time_step: float,
                        speed: float = 5.0, *, gap: float = 0.002,
                        box_thickness: float = 0.1,
                        max_time: float = 0.2) -> float:
    """Coefficient of restitution of the ball against a welded flat box.

    Builds a discrete plant (SAP, "lagged") with gravity off, a free
    BALL_MASS, BALL_RADIUS sphere starting `gap` above the box's top face and
    moving at `speed` towards it along the face normal, simulates until the
    ball has left contact, and returns v_out / v_in of the normal velocity
    (about 0 if the ball stays in contact until `max_time`).

    Raises RuntimeError if the ball's center passes the box's mid-plane
    (from there the contact would push it out through the bottom face).
    """
    config.validate()
    if time_step <= 0 or speed <= 0:
        raise ValueError(
            f"measure_restitution: time_step ({time_step}) and speed "
            f"({speed}) must be > 0")
    builder = DiagramBuilder()
    plant_config = make_plant_config(config, time_step)
    assert MultibodyPlantConfig().discrete_contact_approximation == \
        DISCRETE_CONTACT_APPROXIMATION, "drake's default approximation changed"
    plant, _ = AddMultibodyPlant(plant_config, builder)
    assert plant.get_discrete_contact_approximation() == \
        DiscreteContactApproximation.kLagged
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])

    ball = plant.AddRigidBody(
        "ball", SpatialInertia.SolidSphereWithMass(BALL_MASS, BALL_RADIUS))
    plant.RegisterCollisionGeometry(
        ball, RigidTransform(), Sphere(BALL_RADIUS), "ball",
        ball_proximity_properties(config))
    # Top face of the box is the plane z = 0.
    plant.RegisterCollisionGeometry(
        plant.world_body(), RigidTransform([0.0, 0.0, -box_thickness / 2]),
        Box(0.3, 0.3, box_thickness), "palm",
        surface_proximity_properties(config))
    plant.Finalize()
    diagram = builder.Build()

    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    # Free body state: q = [quaternion wxyz, p_WB], v = [w_WB, v_WB].
    plant.SetPositions(context, [1, 0, 0, 0, 0, 0, BALL_RADIUS + gap])
    plant.SetVelocities(context, [0, 0, 0, 0, 0, -speed])

    t = 0.0
    touched = False
    while t < max_time:
        t += time_step
        simulator.AdvanceTo(t)
        z = plant.GetPositions(context)[6]
        vz = plant.GetVelocities(context)[5]
        if z < BALL_RADIUS:
            touched = True
        if z < -box_thickness / 2:
            raise RuntimeError(
                f"measure_restitution: the ball went through the box "
                f"(center at z = {z:.4f} m); contact too soft for {speed} m/s")
        if touched and z > BALL_RADIUS and vz > 0.0:
            break
    return plant.GetVelocities(context)[5] / speed
