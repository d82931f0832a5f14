"""The ball's bounce: thrown along the normal onto a welded surface (rigid, or one of the hand's
pads) with gravity off, simulated by the plant at a time step, and the same contact law solved
without a time step (the reference).

The reference for point contact integrates Drake's law, m x'' = -k x (1 + d x') with k and d
combined as Drake combines two bodies' (stiffnesses in series, each dissipation weighted by the
other body's stiffness), with scipy's solve_ivp to 1e-10. For hydroelastic contact of the
compliant ball on a rigid surface it integrates the same form with the elastic force of Drake's
sphere pressure field (p = E (1 - r / R), r the distance from the centre) over the plane cut,
F(x) = E [pi a^2 - 2 pi (R^3 - h^3) / (3 R)], h = R - x, a^2 = R^2 - h^2. Compliant-compliant
hydroelastic contact (the ball on a pad) has no closed form here: its reference is the point
law's, which the pads are calibrated to match. The surface is a flat pad or a digit's pad
capsule (with or without a bone): Hertz's ratio between the two (hertz_digit_ratio) is the
digit's reference."""

import dataclasses
import math

import numpy as np
from pydrake.geometry import Box, Capsule, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from scipy.integrate import solve_ivp

from catchbot.contact import (
    BALL_MASS,
    BALL_RADIUS,
    CONTACT_MODELS,
    DIGIT_CORE_RADIUS_M,
    DIGIT_PAD_RADIUS_M,
    DISCRETE_CONTACT_APPROXIMATION,
    MATERIALS,
    combine,
)
from catchbot.scenario import default_simulator_config


@dataclasses.dataclass(frozen=True)
class Bounce:
    """One impact along the normal: rebound / impact speed, the time in contact (s) and the
    largest approach of the ball's centre to the surface after first touch (m). A ball that
    goes through the surface (a hydroelastic digit of pad alone, fast) has a negative
    restitution and an infinite contact time."""

    restitution: float
    contact_time_s: float
    compression_m: float


def point_law_bounce(k: float, d: float, speed: float, mass: float = BALL_MASS) -> Bounce:
    """The bounce of m x'' = -k x (1 + d x') from x = 0, x' = speed (no time step)."""
    return _solve(lambda x: k * x, d, speed, mass)


def hydroelastic_sphere_force(x: float, modulus: float, radius: float = BALL_RADIUS) -> float:
    """N; the elastic force of a compliant sphere pressed x (m) into a rigid plane."""
    if x <= 0.0:
        return 0.0
    x = min(x, radius)
    h = radius - x
    a2 = radius * radius - h * h
    return modulus * (math.pi * a2 - 2.0 * math.pi * (radius**3 - h**3) / (3.0 * radius))


def hydroelastic_law_bounce(
    modulus: float, d: float, speed: float, mass: float = BALL_MASS
) -> Bounce:
    """The bounce of the compliant ball on a rigid plane under the hydroelastic law."""
    return _solve(lambda x: hydroelastic_sphere_force(x, modulus), d, speed, mass)


def _solve(elastic, d: float, speed: float, mass: float) -> Bounce:
    def rhs(t, y):
        x, xdot = y
        force = elastic(x) * (1.0 + d * xdot) if x > 0.0 else 0.0
        return [xdot, -max(force, 0.0) / mass]

    def separated(t, y):
        return y[0] if t > 1e-7 else 1.0

    separated.terminal, separated.direction = True, -1
    sol = solve_ivp(
        rhs, [0.0, 1.0], [0.0, speed], events=separated, rtol=1e-10, atol=1e-13, max_step=1e-5
    )
    return Bounce(-sol.y[1, -1] / speed, float(sol.t[-1]), float(sol.y[0].max()))


def reference_bounce(
    surface: str, model: str, speed: float, ball: str = "rubber_ball"
) -> Bounce | None:
    """The contact law solved without a time step, for the ball (a name in MATERIALS) on
    `surface` (another); None where there is no closed form (compliant-compliant
    hydroelastic)."""
    ball, other = MATERIALS[ball], MATERIALS[surface]
    if model == "point":
        k, d = combine(ball, other)
        return point_law_bounce(k, d, speed)
    if other.hydroelastic_modulus is None:  # rigid: the ball alone is compliant
        return hydroelastic_law_bounce(ball.hydroelastic_modulus, ball.dissipation, speed)
    return None


#: m; the length of a digit's pad capsule (the middle distal phalanx's; its radius is
#: catchbot.contact.DIGIT_PAD_RADIUS_M; sdf/catchbot_arm.sdf, a test checks both).
DIGIT_LENGTH_M = 0.013

#: The surfaces' shapes: "slab", a flat pad (the palm's 25 mm, 0.3 m wide; 10 cm of a rigid
#: material); "digit", a welded capsule of DIGIT_PAD_RADIUS_M lying across the ball's path,
#: hit on its side at its middle, all pad (the models' digits with contact.digit_bones false);
#: "cored_digit", that capsule around a rigid one of DIGIT_CORE_RADIUS_M, the material "bone"
#: (the models' digits).
SHAPES = ("slab", "digit", "cored_digit")


def hertz_digit_ratio() -> float:
    """Hertz's ratio of the impact's contact time (and of its largest compression) on a digit to
    that on a flat pad of the same material at the same speed: both scale as the equivalent
    radius R_e to the power -1/5 (K. L. Johnson, Contact Mechanics, 1985, sec. 11.4), and a
    sphere of radius R on a cylinder of radius r (crossed) has R_e = sqrt(R' R''), 1/R' = 1/R
    along the cylinder, 1/R'' = 1/R + 1/r across it (sec. 4.2, the equivalent sphere of a
    mildly elliptical contact), against R_e = R on the flat. The pads are taken as half-spaces,
    as the flat pad's own stiffness is (catchbot.contact)."""
    r_along, r_across = BALL_RADIUS, 1.0 / (1.0 / BALL_RADIUS + 1.0 / DIGIT_PAD_RADIUS_M)
    return (math.sqrt(r_along * r_across) / BALL_RADIUS) ** -0.2


def bounce_simulator(
    surface: str,
    model: str,
    speed: float,
    time_step: float,
    ball: str = "rubber_ball",
    simulator_config=None,
    shape: str = "slab",
    resolution_hint: float | None = None,
    surface_override=None,
):
    """(simulator, plant, plant_context, ball body) of the bounce, initialised: the ball (a
    name in MATERIALS) 2 mm above a welded surface of the material `surface` of `shape` (a
    name in SHAPES), moving at `speed` (m/s) along the normal, gravity off, on a SAP plant at
    `time_step` (s; 0: a continuous plant, for simulator_config's integrator) with `model`
    "point" or "hydroelastic"; resolution_hint (m) replaces the surface's mesh size, and
    surface_override (a catchbot.contact.MaterialOverride) some of its numbers."""

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(
            time_step=time_step,
            contact_model=CONTACT_MODELS[model],
            discrete_contact_approximation=DISCRETE_CONTACT_APPROXIMATION,
        ),
        builder,
    )
    body = plant.AddRigidBody(
        "ball", SpatialInertia(BALL_MASS, np.zeros(3), UnitInertia.SolidSphere(BALL_RADIUS))
    )
    plant.RegisterCollisionGeometry(
        body, RigidTransform(), Sphere(BALL_RADIUS), "ball", MATERIALS[ball].proximity_properties()
    )
    material = MATERIALS[surface]
    if surface_override is not None:
        material = surface_override.apply(material)
    if resolution_hint is not None:
        material = dataclasses.replace(material, resolution_hint=resolution_hint)
    if shape in ("digit", "cored_digit"):  # its axis along x, its top at z = 0
        geometry, X = (
            Capsule(DIGIT_PAD_RADIUS_M, DIGIT_LENGTH_M),
            RigidTransform(
                RotationMatrix.MakeYRotation(math.pi / 2), [0.0, 0.0, -DIGIT_PAD_RADIUS_M]
            ),
        )
        if shape == "cored_digit":
            plant.RegisterCollisionGeometry(
                plant.world_body(),
                X,
                Capsule(DIGIT_CORE_RADIUS_M, DIGIT_LENGTH_M),
                "core",
                MATERIALS["bone"].proximity_properties(),
            )
    elif shape == "slab":
        thickness = 0.025 if material.hydroelastic_modulus is not None else 0.1
        geometry, X = Box(0.3, 0.3, thickness), RigidTransform([0, 0, -thickness / 2])
    else:
        raise ValueError(f"no bounce shape {shape!r}; there are {SHAPES}")
    plant.RegisterCollisionGeometry(
        plant.world_body(), X, geometry, surface, material.proximity_properties()
    )
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    simulator = Simulator(builder.Build())
    if simulator_config is not None:
        ApplySimulatorConfig(simulator_config, simulator)
    plant_context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetFreeBodyPose(plant_context, body, RigidTransform([0.0, 0.0, BALL_RADIUS + GAP_M]))
    plant.SetFreeBodySpatialVelocity(
        plant_context, body, SpatialVelocity(np.zeros(3), [0.0, 0.0, -speed])
    )
    simulator.Initialize()
    return simulator, plant, plant_context, body


GAP_M = 0.002  # m between the ball and the surface at the start


#: s; the period of the events that bound a continuous (CENIC) bounce's steps: the catch's
#: control period, so that the bounce is integrated as a catch's impact is.
CENIC_SAMPLE_S = 1e-3


def cenic_config(accuracy: float):
    """The default scenario's SimulatorConfig (the catch's: its step limit above the sampling,
    so that the samples' times end the steps) at `accuracy`."""
    config = default_simulator_config()
    config.accuracy = accuracy
    return config


def simulate_bounce(
    surface: str,
    model: str,
    speed: float,
    time_step: float,
    ball: str = "rubber_ball",
    accuracy: float | None = None,
    shape: str = "slab",
    resolution_hint: float | None = None,
    surface_override=None,
) -> Bounce:
    """The ball (a name in MATERIALS) thrown at `speed` (m/s) along the normal onto a welded
    box of `surface` (see bounce_simulator), on a discrete SAP plant at `time_step` (s) with
    `model` "point" or "hydroelastic"; with `accuracy`, on a continuous plant under CENIC at
    that accuracy instead (time_step is then not used), advanced every CENIC_SAMPLE_S as a
    catch is and measured at every step the integrator takes. shape, resolution_hint and
    surface_override: as bounce_simulator's."""

    config = cenic_config(accuracy) if accuracy is not None else None
    h = CENIC_SAMPLE_S if config else time_step
    simulator, plant, plant_context, _ = bounce_simulator(
        surface,
        model,
        speed,
        0.0 if config else time_step,
        ball,
        simulator_config=config,
        shape=shape,
        resolution_hint=resolution_hint,
        surface_override=surface_override,
    )
    # The contact time runs from the touch (the ball starts GAP_M above the surface) to the
    # first sample (a discrete step, or an integrator's step) at which the ball is clear of it
    # again, so it is known to a step.
    state = {"touching": False, "last": None, "lowest": BALL_RADIUS + GAP_M, "v_out": -speed}

    def sample(t):
        z = plant.GetPositions(plant_context)[6]
        in_contact = z < BALL_RADIUS
        if state["touching"] and not in_contact:
            state["last"] = t
        state["touching"] = in_contact
        state["lowest"] = min(state["lowest"], z)
        state["v_out"] = max(state["v_out"], plant.GetVelocities(plant_context)[5])

    def monitor(context):
        sample(context.get_time())
        return EventStatus.Succeeded()

    if config:
        simulator.set_monitor(monitor)
    for k in range(1, int(math.ceil(0.05 / h)) + 1):
        simulator.AdvanceTo(k * h)
        if not config:
            sample(k * h)
    last = state["last"]
    contact_time = (last if last is not None else math.inf) - GAP_M / speed
    return Bounce(state["v_out"] / speed, contact_time, BALL_RADIUS - state["lowest"])


#: The finer CENIC column's accuracy, as a fraction of the given one: CENIC's error estimate
#: grows with the square of its step, so a sixteenth is about a quarter of the step, the
#: discrete columns' refinement (and catchbot convergence's finest).
FINE_ACCURACY_FRACTION = 1.0 / 16.0


def bounce_table(
    ball: str,
    surfaces,
    speeds,
    models,
    time_step: float,
    accuracy: float | None = None,
    shapes=("slab",),
) -> list[dict]:
    """Rows of the ball's bounce on each surface of each shape at each speed and contact model:
    under CENIC at `accuracy` and at a sixteenth of it (if given), on the discrete plant at
    `time_step` and at a quarter of it, and the law solved without a time step (the point
    law's does not depend on the shape; a digit has no hydroelastic reference, a cored one
    none)."""
    rows = []
    for surface in surfaces:
        for shape in shapes:
            for model in models:
                for speed in speeds:
                    rows.append(
                        _bounce_row(ball, surface, shape, model, speed, time_step, accuracy)
                    )
    return rows


def _bounce_row(ball, surface, shape, model, speed, time_step, accuracy) -> dict:
    row = {"surface": surface, "shape": shape, "model": model, "speed_m_s": speed}
    if accuracy is not None:
        row["cenic"] = simulate_bounce(surface, model, speed, 0.0, ball, accuracy, shape)
        row["cenic_fine"] = simulate_bounce(
            surface, model, speed, 0.0, ball, accuracy * FINE_ACCURACY_FRACTION, shape
        )
    for label, h in (("step", time_step), ("quarter", time_step / 4)):
        row[label] = simulate_bounce(surface, model, speed, h, ball, shape=shape)
    row["reference"] = (
        reference_bounce(surface, model, speed, ball)
        if shape == "slab" or (shape == "digit" and model == "point")
        else None
    )
    return row


def format_bounce_table(rows, ball: str, time_step: float, accuracy: float | None = None) -> str:
    def cell(b):
        if b is None:
            return "- | - | -"
        return f"{b.restitution:.3f} | {1e3 * b.contact_time_s:.2f} | {1e3 * b.compression_m:.2f}"

    h = 1e3 * time_step
    columns = []
    if accuracy is not None:
        fine = accuracy * FINE_ACCURACY_FRACTION
        columns += [("cenic", f"cenic {accuracy:g}"), ("cenic_fine", f"cenic {fine:g}")]
    columns += [
        ("step", f"at {h:g} ms"),
        ("quarter", f"at {h / 4:g} ms"),
        ("reference", "without a step"),
    ]
    lines = [
        f"ball: {ball}; restitution | contact (ms) | compression (mm), "
        + (
            f"on a continuous plant under CENIC at accuracy {accuracy:g} and "
            f"{accuracy * FINE_ACCURACY_FRACTION:g}, "
            if accuracy is not None
            else ""
        )
        + f"on a discrete plant at a step of {h:g} ms and {h / 4:g} ms, "
        "and without a time step",
        "| surface | shape | contact | speed (m/s) | "
        + " | ".join(f"{title} | |" for _, title in columns)
        + " |",
        "| --- | --- | --- | --- |" + " --- |" * (3 * len(columns)),
    ]
    for r in rows:
        lines.append(
            f"| {r['surface']} | {r['shape']} | {r['model']} | {r['speed_m_s']:g} | "
            + " | ".join(cell(r[key]) for key, _ in columns)
            + " |"
        )
    if any(r["shape"] != "slab" for r in rows):
        lines.append(
            f"Hertz: on a digit ({1e3 * DIGIT_PAD_RADIUS_M:g} mm pad capsule) the contact "
            f"lasts, and compresses, {hertz_digit_ratio():.3f} times as long (as deep) "
            "as on a flat pad of its material at the same speed."
        )
    return "\n".join(lines)
