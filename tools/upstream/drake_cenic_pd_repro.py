"""Four minimal reproductions of what catchbot works around in Drake 1.51.1's CENIC integrator,
for the reports in docs/drake_reports.md. Needs only pydrake; prints figures, asserts nothing.

1. The sign of a PD actuator's desired velocity. One revolute joint (a rod, no gravity) whose
   PD-controlled actuator tracks a ramp, qd = w t, vd = w. A PD with its vd term settles on the
   ramp (no lag); one whose Kd vd term has the wrong sign settles 2 Kd w / Kp behind it. The
   discrete SAP plant and CENIC on a continuous plant are run side by side.
2. The cost of a connected applied-force input. The same rod and a free ball under CENIC, with
   and without a constant zero spatial force wired to the plant's applied spatial force input:
   the number of steps is the same, the wall time is not.
3. The free flight's first-order drift. A free ball thrown under gravity alone for 0.75 s
   (the thesis's flight) under CENIC at two step bounds and two accuracies, against the
   parabola: CENIC propagates its two half steps, first-order, so the ball trails the
   parabola by g (h/2) t / 2 whatever the accuracy (the error control accepts every step).
4. The friction in ContactResults under CENIC. A ball thrown onto a welded box along its normal
   with 1 m/s of slip (gravity off, point contact): the friction reported by the plant's
   contact results, integrated over the bounce, against the ball's change of momentum, under
   CENIC, under two error-controlled integrators of the plant's own model and on the discrete
   SAP plant; then the slip speed and the reported friction at samples of the contact.

    python tools/upstream/drake_cenic_pd_repro.py
"""

import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ExternallyAppliedSpatialForce,
    MultibodyPlant,
)
from pydrake.multibody.tree import PdControllerGains, RevoluteJoint, SpatialInertia
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

KP, KD, W = 100.0, 10.0, 1.0  # N m / rad, N m s / rad, rad/s


def rod_plant(builder, time_step: float) -> tuple[MultibodyPlant, object]:
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    rod = plant.AddRigidBody("rod", SpatialInertia.SolidBoxWithMass(1.0, 1.0, 0.05, 0.05))
    joint = plant.AddJoint(
        RevoluteJoint("pin", plant.world_frame(), rod.body_frame(), [0.0, 0.0, 1.0])
    )
    actuator = plant.AddJointActuator("motor", joint)
    actuator.set_controller_gains(PdControllerGains(p=KP, d=KD))
    return plant, joint


def ramp_lag(time_step: float) -> float:
    """rad: how far the joint trails qd = W t after 3 s."""
    builder = DiagramBuilder()
    plant, joint = rod_plant(builder, time_step)
    plant.Finalize()
    t = np.array([0.0, 10.0])
    ramp = PiecewisePolynomial.FirstOrderHold(t, np.vstack([W * t, [W, W]]))
    source = builder.AddSystem(TrajectorySource(ramp))
    builder.Connect(
        source.get_output_port(),
        plant.get_desired_state_input_port(plant.GetModelInstanceByName("DefaultModelInstance")),
    )
    diagram = builder.Build()
    simulator = Simulator(diagram)
    if time_step == 0.0:
        ApplySimulatorConfig(
            SimulatorConfig(integration_scheme="cenic", accuracy=1e-5, max_step_size=1e-3),
            simulator,
        )
    simulator.AdvanceTo(3.0)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    return W * 3.0 - joint.get_angle(context)


def ball_and_rod_wall(zero_force: bool) -> tuple[float, int]:
    """(wall time (s), steps) of the rod held still and a ball falling 1 s under CENIC."""
    builder = DiagramBuilder()
    plant, joint = rod_plant(builder, 0.0)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -9.81])
    ball = plant.AddRigidBody("ball", SpatialInertia.SolidSphereWithMass(0.12, 0.025))
    plant.Finalize()
    held = PiecewisePolynomial(np.zeros(2))
    source = builder.AddSystem(TrajectorySource(held))
    builder.Connect(
        source.get_output_port(),
        plant.get_desired_state_input_port(plant.GetModelInstanceByName("DefaultModelInstance")),
    )
    if zero_force:
        force = ExternallyAppliedSpatialForce()
        force.body_index = ball.index()
        force.F_Bq_W = SpatialForce(np.zeros(3), np.zeros(3))
        zero = builder.AddSystem(ConstantValueSource(AbstractValue.Make([force])))
        builder.Connect(zero.get_output_port(), plant.get_applied_spatial_force_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ApplySimulatorConfig(
        SimulatorConfig(integration_scheme="cenic", accuracy=1e-5, max_step_size=1e-4), simulator
    )
    start = time.perf_counter()
    simulator.AdvanceTo(1.0)
    return time.perf_counter() - start, simulator.get_num_steps_taken()


def free_flight_drift(max_step: float, accuracy: float) -> tuple[float, int]:
    """(m, steps): the ball's height less the parabola's after 0.75 s of free flight."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.math import SpatialVelocity

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    ball = plant.AddRigidBody("ball", SpatialInertia.SolidSphereWithMass(0.12, 0.025))
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    p0, v0, t = np.array([0.0, 3.0, 0.0]), np.array([0.0, -3.7, 3.7]), 0.75
    plant.SetFreeBodyPose(plant_context, ball, RigidTransform(p0))
    plant.SetFreeBodySpatialVelocity(plant_context, ball, SpatialVelocity(np.zeros(3), v0))
    simulator = Simulator(diagram, context)
    ApplySimulatorConfig(
        SimulatorConfig(integration_scheme="cenic", accuracy=accuracy, max_step_size=max_step),
        simulator,
    )
    simulator.AdvanceTo(t)
    z = plant.EvalBodyPoseInWorld(plant_context, ball).translation()[2]
    g = -plant.gravity_field().gravity_vector()[2]
    return z - (p0[2] + v0[2] * t - 0.5 * g * t * t), simulator.get_num_steps_taken()


BALL_M, BALL_R = 0.12, 0.025  # kg, m


def slipping_bounce(time_step: float, scheme: str | None, accuracy: float = 1e-5):
    """(reported friction impulse, reported normal impulse, the ball's change of momentum
    along the slip and the normal (N s), [(t, slip speed, friction, normal force) at each
    sample in contact]) of the ball thrown at (1, 0, -5) m/s onto a box."""
    from pydrake.geometry import AddContactMaterial, Box, ProximityProperties, Sphere
    from pydrake.math import RigidTransform
    from pydrake.multibody.math import SpatialVelocity
    from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
    from pydrake.systems.framework import EventStatus

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=time_step, contact_model="point"), builder
    )
    ball = plant.AddRigidBody("ball", SpatialInertia.SolidSphereWithMass(BALL_M, BALL_R))
    props = ProximityProperties()
    AddContactMaterial(
        dissipation=0.3, point_stiffness=2e4, friction=CoulombFriction(0.3, 0.3), properties=props
    )
    plant.RegisterCollisionGeometry(ball, RigidTransform(), Sphere(BALL_R), "ball", props)
    plant.RegisterCollisionGeometry(
        plant.world_body(), RigidTransform([0, 0, -0.05]), Box(0.3, 0.3, 0.1), "box", props
    )
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    simulator = Simulator(builder.Build())
    if scheme:
        ApplySimulatorConfig(
            SimulatorConfig(integration_scheme=scheme, accuracy=accuracy, max_step_size=1e-3),
            simulator,
        )
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetFreeBodyPose(context, ball, RigidTransform([0.0, 0.0, BALL_R + 0.002]))
    v0 = np.array([1.0, 0.0, -5.0])
    plant.SetFreeBodySpatialVelocity(context, ball, SpatialVelocity(np.zeros(3), v0))
    samples = []

    def monitor(root_context):
        results = plant.get_contact_results_output_port().Eval(context)
        f, slip = np.zeros(3), None
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            sign = 1.0 if info.bodyB_index() == ball.index() else -1.0
            f += sign * np.asarray(info.contact_force())
            slip = info.slip_speed()
        samples.append((root_context.get_time(), f, slip))
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    simulator.Initialize()
    simulator.AdvanceTo(0.03)
    t = np.array([s[0] for s in samples])
    f = np.array([s[1] for s in samples])
    if time_step > 0.0:  # a discrete step's contact results are the forces over that step
        impulse = np.sum(f[1:] * np.diff(t)[:, None], axis=0)
    else:
        impulse = np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)[:, None], axis=0)
    v1 = plant.EvalBodySpatialVelocityInWorld(context, ball).translational()
    momentum = BALL_M * (v1 - v0)
    touching = [
        (ti, s[2], float(np.linalg.norm(s[1][:2])), abs(s[1][2]))
        for ti, s in zip(t, samples)
        if s[2] is not None
    ]
    return impulse[0], impulse[2], momentum[0], momentum[2], touching


def main() -> int:
    print(
        f"1. A PD (Kp {KP}, Kd {KD}) tracking qd = {W} t rad, vd = {W} rad/s; after 3 s the "
        f"joint trails by (a correct PD: 0; one with -Kd vd: 2 Kd w / Kp = "
        f"{2 * KD * W / KP:.3f} rad):"
    )
    print(f"   discrete SAP, 1 ms: {ramp_lag(1e-3):.4f} rad")
    print(f"   CENIC, accuracy 1e-5: {ramp_lag(0.0):.4f} rad")
    print("2. The rod held, a ball falling 1 s, CENIC with 0.1 ms steps at most (best of 3):")
    for wired in (False, True):
        wall, steps = min(ball_and_rod_wall(wired) for _ in range(3))
        label = "a zero force wired to the applied spatial force input" if wired else "nothing"
        print(f"   {label}: {wall:.3f} s, {steps} steps")
    print(
        "3. A free ball thrown at (0, -3.7, 3.7) m/s, after 0.75 s under CENIC, against the "
        "parabola (first-order half steps: g (h/2) t / 2 below it):"
    )
    for max_step in (1e-3, 1e-4):
        for accuracy in (1e-3, 1e-5):
            drift, steps = free_flight_drift(max_step, accuracy)
            print(
                f"   steps of {1e3 * max_step:g} ms at most, accuracy {accuracy:g}: "
                f"{1e3 * drift:+.3f} mm ({steps} steps; g (h/2) t / 2 = "
                f"{-1e3 * 9.81 * max_step / 2 * 0.75 / 2:.3f} mm)"
            )
    print(
        "4. A ball thrown at (1, 0, -5) m/s onto a box (point contact, mu 0.3, gravity off): "
        "the friction in ContactResults integrated over the bounce against the ball's change "
        f"of momentum (the rolling limit: -2/7 m v = {-2 / 7 * BALL_M:.4f} N s):"
    )
    runs = (
        ("CENIC, accuracy 1e-5", 0.0, "cenic", 1e-5),
        ("CENIC, accuracy 1e-7", 0.0, "cenic", 1e-7),
        ("runge_kutta3, accuracy 1e-6", 0.0, "runge_kutta3", 1e-6),
        ("implicit_euler, accuracy 1e-6", 0.0, "implicit_euler", 1e-6),
        ("discrete SAP, 0.1 ms", 1e-4, None, 0.0),
    )
    touching = {}
    for label, h, scheme, accuracy in runs:
        friction, normal, m_slip, m_normal, touching[label] = slipping_bounce(h, scheme, accuracy)
        print(
            f"   {label}: reported {friction:+.4f} N s along the slip, {normal:+.4f} along "
            f"the normal; momentum {m_slip:+.4f} and {m_normal:+.4f} N s"
        )
    print("   at samples of the contact (slip m/s, reported friction / normal force):")
    for label in ("CENIC, accuracy 1e-5", "runge_kutta3, accuracy 1e-6"):
        rows = touching[label]
        picks = [rows[k] for k in np.linspace(0, len(rows) - 1, 6).astype(int)[1:-1]]
        print(
            f"   {label}: "
            + "; ".join(f"{1e3 * t:.1f} ms {slip:.1e}, {ft / fn:.3f}" for t, slip, ft, fn in picks)
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
