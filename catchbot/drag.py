"""Air drag on the ball: the quadratic drag law, the flight it gives (solved without a time step,
the reference), and its two ways onto the plant's ball: a LeafSystem on the plant's applied-force
input (AirDrag; a discrete plant's) and the ball joint's damping (JointDampingDrag; a continuous
plant's by default).

    F = -1/2 rho Cd A |v| v,  A = pi r^2

The numbers: dry air at 20 deg C and 101.325 kPa has rho = 1.204 kg/m^3 (the ideal-gas density,
p / (R_specific T) with R_specific = 287.05 J/(kg K)). A smooth sphere's drag coefficient is about
0.47 across the subcritical range 1e3 < Re < 2e5 (the standard drag curve of a sphere, as in
Schlichting & Gersten, Boundary-Layer Theory, Springer); the thesis's ball (50 mm) at 3-9 m/s has
Re = v D / nu = 1e4-3e4 (nu = 1.5e-5 m^2/s), inside it."""

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem
from scipy.integrate import solve_ivp

from catchbot.ballistics import GRAVITY

AIR_DENSITY_KG_M3 = 1.204  # dry air, 20 deg C, 101.325 kPa
SPHERE_DRAG_COEFFICIENT = 0.47  # smooth sphere, 1e3 < Re < 2e5


@dataclasses.dataclass
class DragConfig:
    """Air drag on the ball (off in the thesis's vacuum)."""

    enabled: bool = False
    air_density_kg_m3: float = AIR_DENSITY_KG_M3
    drag_coefficient: float = SPHERE_DRAG_COEFFICIENT
    # How a continuous plant gets the drag: "joint_damping" (JointDampingDrag: the ball's
    # floating joint damped by 1/2 rho Cd A |v|, the speed updated once a control period) or
    # "applied_force" (the AirDrag system on the plant's applied-force input, as a discrete
    # plant always gets it). JointDampingDrag says why the first is the default.
    on_continuous_plant: str = "joint_damping"

    def validate(self) -> None:
        if self.on_continuous_plant not in ("joint_damping", "applied_force"):
            raise ValueError(
                f"drag on_continuous_plant must be 'joint_damping' or "
                f"'applied_force', got {self.on_continuous_plant!r}"
            )
        if not (math.isfinite(self.air_density_kg_m3) and 0.0 <= self.air_density_kg_m3 <= 2.0):
            raise ValueError(
                f"drag air_density_kg_m3 must be in [0, 2] kg/m^3, got {self.air_density_kg_m3}"
            )
        if not (math.isfinite(self.drag_coefficient) and 0.0 <= self.drag_coefficient <= 2.0):
            raise ValueError(
                f"drag drag_coefficient must be in [0, 2], got {self.drag_coefficient}"
            )

    def damping(self, radius: float) -> float:
        """N s^2/m^2: the drag's force per squared speed, rho Cd A / 2."""
        return 0.5 * self.air_density_kg_m3 * self.drag_coefficient * math.pi * radius**2

    def k(self, mass: float, radius: float) -> float:
        """1/m: the drag's acceleration per squared speed, rho Cd A / (2 m)."""
        return self.damping(radius) / mass


def drag_force(v_W, config: DragConfig, radius: float) -> np.ndarray:
    """N, in W: the drag on a ball of `radius` (m) moving at v_W (m/s) through still air."""
    v = np.asarray(v_W, dtype=float)
    return -config.damping(radius) * float(np.linalg.norm(v)) * v


def drag_flight(
    p0, v0, times, mass: float, radius: float, config: DragConfig, g: float = GRAVITY
) -> tuple[np.ndarray, np.ndarray]:
    """(positions, velocities) (len(times), 3) of the ball's free flight with drag, solved
    without a time step (scipy's solve_ivp, tolerances 1e-12): the reference."""

    k = config.k(mass, radius)
    gravity = np.array([0.0, 0.0, -g])

    def rhs(_, y):
        v = y[3:]
        return np.concatenate([v, gravity - k * np.linalg.norm(v) * v])

    times = np.asarray(times, dtype=float)
    y0 = np.concatenate([np.asarray(p0, dtype=float), np.asarray(v0, dtype=float)])
    sol = solve_ivp(rhs, (0.0, float(times.max())), y0, t_eval=times, rtol=1e-12, atol=1e-12)
    return sol.y[:3].T, sol.y[3:].T


def drag_plane_crossing(
    p0,
    v0,
    mass: float,
    radius: float,
    config: DragConfig,
    plane_y: float,
    resolution_s: float = 1e-5,
    horizon_s: float = 3.0,
) -> tuple[float, np.ndarray]:
    """(time, position) where the drag flight first reaches the plane y_W = plane_y going
    towards -y, to resolution_s (the first sample past it)."""
    times = np.arange(0.0, horizon_s, resolution_s)
    p, _ = drag_flight(p0, v0, times, mass, radius, config)
    past = np.flatnonzero(p[:, 1] <= plane_y)
    if not len(past):
        raise ValueError(f"the flight does not reach y = {plane_y} m within {horizon_s} s")
    return float(times[past[0]]), p[past[0]]


class AirDrag(LeafSystem):
    """The drag force on the plant's ball.

    Input ``ball_state``: the ball's model-instance state [quaternion (4), position (3),
    angular velocity (3), velocity (3)] (plant.get_state_output_port(ball)). Output
    ``spatial_forces``: one ExternallyAppliedSpatialForce on the ball's origin, for
    plant.get_applied_spatial_force_input_port().

    With `hold_period_s` the force is computed from the state every hold_period_s (and at
    initialization) and held in between, as a discrete plant holds its inputs over a step.
    The continuous plant needs it: Drake's CENIC linearizes, at every step, each system whose
    output feeds the plant and depends on its state, and that doubled the wall time of a catch
    in air (measured at the grid's centre, before the hold: 11.7 s against 5.7 s in a vacuum;
    6.3 s held). Over a 1 ms hold gravity turns the ball's velocity by g h = 0.01 m/s, so the
    held force is within 0.5 % of the exact one at the speeds of a throw, and the flight within
    0.1 mm (tests/test_drag.py). Without it the output follows the state directly (the discrete
    plant samples it once a step itself)."""

    def __init__(
        self, ball_body, config: DragConfig, radius: float, hold_period_s: float | None = None
    ):
        super().__init__()
        self._body_index = ball_body.index()
        self._config, self._radius = config, radius
        self._state = self.DeclareVectorInputPort("ball_state", 13)
        if hold_period_s is None:
            self.DeclareAbstractOutputPort(
                "spatial_forces",
                lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
                lambda context, output: output.set_value([self._applied(self._force(context))]),
            )
            return
        self._held = self.DeclareDiscreteState(3)  # N, the force in W
        self.DeclarePeriodicDiscreteUpdateEvent(hold_period_s, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            lambda context, output: output.set_value(
                [self._applied(context.get_discrete_state(self._held).get_value())]
            ),
            prerequisites_of_calc={self.xd_ticket()},
        )

    def _force(self, context) -> np.ndarray:
        return drag_force(self._state.Eval(context)[10:13], self._config, self._radius)

    def _update(self, context, discrete_state):
        discrete_state.set_value(self._held, self._force(context))

    def _applied(self, f_W) -> ExternallyAppliedSpatialForce:
        return force_at_origin(self._body_index, f_W)


class JointDampingDrag:
    """The drag on a continuous plant's ball as the viscous damping of its floating joint:
    translational damping c = 1/2 rho Cd A |v| (N s/m), so that the joint's force -c v is the
    quadratic law at the speed |v| the damping was last set from. update(root_context) sets c
    from the ball's velocity in that context; the caller calls it once a control period
    (CatchDiagram.advance_to does, between its AdvanceTo calls: a Simulator monitor may not
    modify the context) and after setting the ball's state.

    Why not the AirDrag system: Drake 1.51.1's CENIC finite-differences the plant's
    applied-force input over all the plant's velocities at every step once anything is
    connected to it, even a constant zero (docs/drake_reports.md, report 2). Measured by
    `python benchmarks/camera_benchmark.py --repeat 5`: a camera's catch in air cost 1.42
    times a perfect one with the force, 1.29 with this damping (1.16 in a vacuum). The plant's
    own joint damping is in CENIC's convex problem instead (icf_builder.cc: D0 from
    EvalJointDampingCache, solved implicitly as M + dt D). Held over a period like the force,
    and implicit in v within it, the flight is within 0.1 mm of the force's
    (tests/test_drag.py). The floating joint's velocities are [w_WB; v_WB], both in W, so the
    isotropic damping on the last three is the drag in W."""

    def __init__(self, plant, ball_body, config: DragConfig, radius: float):
        joints = [
            plant.get_joint(i)
            for i in plant.GetJointIndices(ball_body.model_instance())
            if plant.get_joint(i).child_body().index() == ball_body.index()
        ]
        if [j.type_name() for j in joints] != ["quaternion_floating"]:
            raise ValueError(
                f"JointDampingDrag needs the ball on one quaternion floating "
                f"joint, got {[j.type_name() for j in joints]}"
            )
        joint = joints[0]
        self._plant, self._joint = plant, joint
        self._c = config.damping(radius)

    def update(self, root_context) -> None:
        context = self._plant.GetMyMutableContextFromRoot(root_context)
        v = self._joint.get_translational_velocity(context)  # v_WB, from the state
        c = self._c * float(np.linalg.norm(v))
        self._joint.SetDampingVector(context, np.array([0.0, 0.0, 0.0, c, c, c]))


def force_at_origin(body_index, f_W) -> ExternallyAppliedSpatialForce:
    """The force f_W (N, in W) on a body's origin, no torque, for the plant's applied spatial
    force input."""
    force = ExternallyAppliedSpatialForce()
    force.body_index = body_index
    force.p_BoBq_B = np.zeros(3)
    force.F_Bq_W = SpatialForce(tau=np.zeros(3), f=np.asarray(f_W, dtype=float))
    return force


__all__ = [
    "AirDrag",
    "DragConfig",
    "JointDampingDrag",
    "drag_flight",
    "drag_force",
    "drag_plane_crossing",
    "force_at_origin",
]
