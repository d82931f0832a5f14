"""The catch as a Drake systems diagram: plant and scene graph, ball sensing and prediction, the
trajectory source (the catch plan), PD control (inside the plant) and the grasp, with loggers.

    ball state --> BallSensor --> BallPredictor --catch--> CatchTrajectorySource --+
       (or --> BallCamera --> BallFilter --catch-->)            |plan                |
                                                                v                    |
                                                          GraspSequencer ------------+
    plant (implicit PD actuators) <-- desired state [arm q_d, v_d; hand q_d, v_d] <------+

``catch`` carries a PredictedCatch (catchbot.prediction) and ``plan`` the PlanRecord the arm
follows, with its catch's phases (abstract ports). With air the ball is dragged: by
its floating joint's damping on a continuous plant (JointDampingDrag, updated by simulate_catch),
by AirDrag on the plant's applied-force input on a discrete one.

PD control: the arm's Table 5.2 gains (and the digits') are the plant's own PD actuators
(``JointActuator.set_controller_gains``), which the continuous plant's CENIC and the discrete
plant's SAP both integrate implicitly. The thesis ran its explicit PD at a 2e-5 s step; the
distal links are so light (forearm 1e-4 kg m^2) that the same explicit law evaluated once per
1 ms step is unstable (kp * h^2 / I >> 1), while the implicit one is stable at any step. It is
the same law: tau = -kp (q - q_d) - kd (v - v_d).
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.value import AbstractValue
from pydrake.geometry import RoleAssign, SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.framework import Diagram, DiagramBuilder, TriggerType
from pydrake.systems.primitives import (
    Adder,
    ConstantValueSource,
    ConstantVectorSource,
    LogVectorOutput,
    MatrixGain,
    Multiplexer,
    VectorLogSink,
)

from catchbot.clearance import shared_arm_clearance
from catchbot.contact import BALL_RADIUS, MATERIALS
from catchbot.drag import AirDrag, JointDampingDrag, force_at_origin
from catchbot.estimation import FlightModel
from catchbot.kinematics import ARM_JOINT_LIMITS, JOINT_NAMES, Q_HOME, R_W_T
from catchbot.metrics import BinGeometry
from catchbot.scenario import Scenario
from catchbot.systems import (
    ArmFeedforward,
    BallCamera,
    BallContactMonitor,
    BallFilter,
    BallPredictor,
    BallSensor,
    CatchTrajectorySource,
    GraspSequencer,
)


def _models_dir() -> Path:
    """The models' folder: the installed package data of catchbot.models (sdf/ of the
    repository in an editable install)."""
    from importlib.resources import files

    return Path(str(files("catchbot.models")))


MODELS_DIR = _models_dir()


def load_bin_geometry(scenario: Scenario) -> BinGeometry:
    """Where the bin of a scenario is and its inside (sdf/bin.yaml, written with sdf/bin.sdf by
    tools/make_models.py), for the in-the-bin verdict."""
    data = yaml.safe_load(Path(model_path("bin.yaml")).read_text())
    return BinGeometry(
        np.asarray(scenario.bin_position, dtype=float),
        tuple(data["inner_size_xy"]),
        float(data["wall_height"]),
        float(data["liner_thickness"]),
    )


def actuator_limits() -> dict[str, float]:
    """N m, each actuated joint's torque limit (sdf/actuator_limits.yaml)."""
    data = yaml.safe_load(Path(model_path("actuator_limits.yaml")).read_text())
    return {joint: float(limit) for joint, limit in data["effort_limits_Nm"].items()}


def model_path(name: str) -> str:
    """Absolute path of a model in sdf/ (e.g. "catchbot_arm.sdf")."""
    path = MODELS_DIR / name
    if not path.exists():
        raise FileNotFoundError(
            f"model {path} not found (catchbot's package data "
            f"catchbot.models: reinstall with `pip install .`)"
        )
    return str(path)


@dataclasses.dataclass(frozen=True)
class Digit:
    """One digit of the hand: its actuated (proximal) joint, the joints that follow it, and its
    open and closed positions (rad, of the proximal joint)."""

    name: str
    joint: str
    dependent_joints: tuple[str, ...]
    multipliers: tuple[float, ...]  # q_dependent = multiplier * q_proximal (coupler constraints)
    open_rad: float
    closed_rad: float

    def bodies(self, plant, instance) -> list:
        """The phalanges: the child bodies of the digit's joints."""
        return [
            plant.GetJointByName(j, instance).child_body()
            for j in (self.joint, *self.dependent_joints)
        ]


def load_hand() -> list[Digit]:
    """The digits as documented in sdf/hand.yaml (written by tools/make_models.py)."""
    data = yaml.safe_load(Path(model_path("hand.yaml")).read_text())
    return [
        Digit(
            name=name,
            joint=d["proximal_joint"],
            dependent_joints=tuple(d["dependent_joints"]),
            multipliers=tuple(float(v["multiplier"]) for v in d["dependent_joints"].values()),
            open_rad=float(d["open_rad"]),
            closed_rad=float(d["closed_rad"]),
        )
        for name, d in data["digits"].items()
    ]


@dataclasses.dataclass
class CatchDiagram:
    """The built diagram and handles to what is inside it."""

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    arm: object  # ModelInstanceIndex
    ball: object
    digits: list[Digit]
    predictor: BallPredictor | BallFilter  # what turns the ball's sensing into the catch
    trajectory_source: CatchTrajectorySource
    grasp: GraspSequencer
    contact_monitor: BallContactMonitor
    loggers: dict[str, VectorLogSink]
    actuator_joints: list[str]  # joint of each entry of the actuation log, in order
    arm_q_index: np.ndarray  # where the six arm joints are in the arm's logged positions
    digit_q_index: np.ndarray  # ... and each digit's proximal joint
    camera: BallCamera | None = None  # a camera scenario's
    # A continuous plant's drag (JointDampingDrag), updated once every drag_period_s by
    # advance_to (a plain simulator.AdvanceTo would keep the damping at the throw's speed).
    # None without air, or with AirDrag in the diagram.
    drag_damping: JointDampingDrag | None = None
    drag_period_s: float = 1e-3  # s: the scenario's control period

    def advance_to(self, simulator, t_final: float):
        """simulator.AdvanceTo(t_final) on this diagram's context, with the drag's damping set
        from the ball's speed once every drag_period_s where the plant has it (a Simulator
        monitor may not modify the context, so the loop does); stops at a termination
        condition. The damping is left set from the speed at the end, so that a later call
        goes on as one call would. Returns the last AdvanceTo's SimulatorStatus."""
        if self.drag_damping is None:
            return simulator.AdvanceTo(t_final)
        context = simulator.get_mutable_context()
        k = int(math.floor(context.get_time() / self.drag_period_s + 1e-9))
        while True:
            k += 1
            status = simulator.AdvanceTo(min(k * self.drag_period_s, t_final))
            if status.reason() == status.ReturnReason.kReachedTerminationCondition:
                return status
            self.drag_damping.update(context)
            if context.get_time() >= t_final:
                return status

    def new_context(self, random_seed: int):
        """A fresh root context for one run (every state, log and parameter at its default),
        the camera's draws seeded with random_seed."""
        context = self.diagram.CreateDefaultContext()
        if self.camera is not None:
            self.camera.set_seed(self.camera.GetMyMutableContextFromRoot(context), random_seed)
        return context

    def set_initial_state(self, context, p_WBall, v_WBall, q_arm=Q_HOME) -> None:
        """Arm at q_arm (the thesis's home pose), hand open, ball at p_WBall moving at v_WBall
        (m, m/s, at t = 0).

        The discrete plant moves a body by its end-of-step velocity (symplectic Euler), so its
        velocity state is the body's mean velocity over the step just taken: the velocity half
        a step earlier. The ball's state is set to that, v_WBall - g h / 2, so that its free
        flight is the parabola of (p_WBall, v_WBall) at every step (started at v_WBall it falls
        g h t / 2 below it: 3.7 mm after 0.75 s at 1 ms)."""
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        for name, q in zip(JOINT_NAMES, q_arm):
            self.plant.GetJointByName(name, self.arm).set_angle(plant_context, q)
        set_hand(self.plant, plant_context, self.arm, self.digits, closed=False)
        set_ball(
            self.plant,
            plant_context,
            self.ball,
            p_WBall,
            np.asarray(v_WBall, dtype=float) - half_step_velocity(self.plant),
        )
        if self.drag_damping is not None:
            self.drag_damping.update(context)


#: Feed a continuous plant's PD vd = 0 and qd + (Kd / Kp) vd (build_catch_diagram says why); a
#: test turns it off to show the fault it works around is still there.
CENIC_DESIRED_VELOCITY_WORKAROUND = True


def half_step_velocity(plant) -> np.ndarray:
    """g h / 2 (m/s, in W): the free flight's velocity change over half a time step."""
    return 0.5 * plant.time_step() * np.asarray(plant.gravity_field().gravity_vector())


def set_ball(plant, plant_context, ball, p_WBall, v_WBall=(0.0, 0.0, 0.0)) -> None:
    """The ball (model instance `ball`) at p_WBall (m), moving at v_WBall (m/s), not spinning."""
    from pydrake.multibody.math import SpatialVelocity

    body = plant.GetBodyByName("ball", ball)
    plant.SetFreeBodyPose(plant_context, body, RigidTransform(np.asarray(p_WBall, dtype=float)))
    plant.SetFreeBodySpatialVelocity(
        plant_context, body, SpatialVelocity(w=np.zeros(3), v=np.asarray(v_WBall, dtype=float))
    )


def set_hand(plant, plant_context, arm, digits, closed: bool) -> None:
    """Put every digit at its open or closed position, the coupled joints consistent with it."""
    for digit in digits:
        q = digit.closed_rad if closed else digit.open_rad
        plant.GetJointByName(digit.joint, arm).set_angle(plant_context, q)
        for joint, multiplier in zip(digit.dependent_joints, digit.multipliers):
            plant.GetJointByName(joint, arm).set_angle(plant_context, multiplier * q)


def digit_bones(plant, scene_graph, arm) -> list:
    """The GeometryIds of the digits' bones (sdf/catchbot_arm.sdf: each phalanx's collision
    "<phalanx>_bone", material "bone", inside its pad)."""
    inspector = scene_graph.model_inspector()
    return [
        g
        for d in load_hand()
        for body in d.bodies(plant, arm)
        for g in plant.GetCollisionGeometriesForBody(body)
        if inspector.GetName(g).endswith("_bone")
    ]


def _apply_material_overrides(plant, scene_graph, scenario, arm, ball) -> None:
    """Where the scenario names another material for the ball or the hand's pads
    (contact.ball_material, contact.hand_material, contact.ball, contact.hand) or the digits'
    pads alone (contact.digits), give those geometries its properties; otherwise the models'
    own stand (catchbot.contact.MODEL_MATERIALS). The digits' bones keep theirs."""
    source = plant.get_source_id()
    bones = set(digit_bones(plant, scene_graph, arm))
    phalanges = [b for d in load_hand() for b in d.bodies(plant, arm)]
    for part, bodies in (
        ("ball", [plant.GetBodyByName("ball", ball)]),
        ("hand", hand_bodies(plant, arm)),
        ("digits", phalanges),
    ):
        material = scenario.contact.replaced(part)
        if material is None:
            continue
        props = material.proximity_properties()
        for body in bodies:
            for g in plant.GetCollisionGeometriesForBody(body):
                if g not in bones:
                    scene_graph.AssignRole(source, g, props, RoleAssign.kReplace)


def _exclude_digit_bones(plant, scene_graph, arm) -> None:
    """contact.digit_bones false: the digits' bones collide with nothing (the digits are then pad
    all through). Call it once every geometry is registered."""
    from pydrake.geometry import CollisionFilterDeclaration, GeometrySet

    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeBetween(
            GeometrySet(digit_bones(plant, scene_graph, arm)),
            GeometrySet(scene_graph.model_inspector().GetAllGeometryIds()),
        )
    )


def hand_bodies(plant, arm) -> list:
    """The palm and every phalanx."""
    bodies = [plant.GetBodyByName("palm", arm)]
    for digit in load_hand():
        bodies += digit.bodies(plant, arm)
    return bodies


def _add_bin_stand(plant, bin_, scenario: Scenario) -> None:
    """A stand under the bin, from the underside of its floor down to the room's floor, so that
    the bin stands on something wherever the scenario puts it (its size is the scenario's)."""
    from pydrake.geometry import Box

    data = yaml.safe_load(Path(model_path("bin.yaml")).read_text())
    top = -float(data["floor_thickness"])  # the underside of the bin's floor, bin frame
    height = scenario.bin_position[2] + top - scenario.floor_z
    if height < 1e-3:
        return  # the bin's floor is on the room's floor
    size = [float(v) for v in data["inner_size_xy"]]
    X = RigidTransform([0.0, 0.0, top - height / 2])
    body = plant.GetBodyByName("bin", bin_)
    shape = Box(size[0], size[1], height)
    plant.RegisterCollisionGeometry(
        body, X, shape, "stand", MATERIALS["rigid"].proximity_properties()
    )
    plant.RegisterVisualGeometry(body, X, shape, "stand", [0.55, 0.55, 0.55, 1.0])


@dataclasses.dataclass
class Scene:
    """The plant and scene graph of a scenario: the room, the arm (PD gains set), the ball and
    the bin, finalized."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    arm: object  # ModelInstanceIndex
    ball: object
    digits: list[Digit]


def weld_arm(plant, arm) -> None:
    """The arm's base frame (the thesis's T) at the world's origin, y up (R_W_T)."""
    plant.WeldFrames(
        plant.world_frame(),
        plant.GetFrameByName("arm_base", arm),
        RigidTransform(RotationMatrix(R_W_T), np.zeros(3)),
    )


def add_scene(builder: DiagramBuilder, scenario: Scenario) -> Scene:
    """Adds the scenario's plant (discrete, SAP) and scene graph to builder."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config(), builder)
    parser = Parser(plant)
    arm = parser.AddModels(model_path("catchbot_arm.sdf"))[0]
    ball = parser.AddModels(model_path("ball.sdf"))[0]
    bin_ = parser.AddModels(model_path("bin.sdf"))[0]
    room = parser.AddModels(model_path("room.sdf"))[0]
    weld_arm(plant, arm)
    plant.WeldFrames(
        plant.world_frame(),
        plant.GetFrameByName("bin", bin_),
        RigidTransform(np.asarray(scenario.bin_position)),
    )
    plant.WeldFrames(
        plant.world_frame(),
        plant.GetFrameByName("room", room),
        RigidTransform([0.0, 0.0, scenario.floor_z]),
    )
    _add_bin_stand(plant, bin_, scenario)
    _apply_material_overrides(plant, scene_graph, scenario, arm, ball)
    if not scenario.contact.digit_bones:
        _exclude_digit_bones(plant, scene_graph, arm)

    digits = load_hand()
    gains = scenario.arm_gains
    for name, kp, kd in zip(JOINT_NAMES, gains.kp, gains.kd):
        actuator = plant.GetJointActuatorByName(name, arm)
        actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))
    for digit in digits:
        plant.GetJointActuatorByName(digit.joint, arm).set_controller_gains(
            PdControllerGains(p=scenario.hand_gains.kp, d=scenario.hand_gains.kd)
        )
    limits = scenario.arm_joint_limits()
    if limits is not ARM_JOINT_LIMITS:  # the SDF's are the human ranges
        for name, lower, upper in zip(JOINT_NAMES, limits.lower, limits.upper):
            plant.GetJointByName(name, arm).set_position_limits([lower], [upper])
    if scenario.apply_torque_limits:
        for joint, limit in actuator_limits().items():
            plant.GetJointActuatorByName(joint, arm).set_effort_limit(limit)
    plant.Finalize()
    return Scene(plant, scene_graph, arm, ball, digits)


def build_catch_diagram(
    scenario: Scenario, meshcat=None, log_period: float | None = None
) -> CatchDiagram:
    """The catch diagram for a scenario. Visualization only when a Meshcat is given. log_period
    (s): the logs' period instead of scenario.sample_period_s; on a continuous plant a whole
    number of control periods whose event times round alike, as the camera's."""
    if (
        log_period is not None
        and scenario.continuous
        and not (scenario.events_on_control_events(log_period))
    ):
        # Measured: at 0.05 s the 20 Hz log events fell a hair from control events, and the
        # sliver steps threw the centre catch's ball 100 m (54,436 steps instead of 3,711).
        raise ValueError(
            f"log_period {log_period:g} s is not a whole number of control "
            f"periods ({scenario.control_period_s:g} s) whose event times round "
            f"alike (e.g. 0.002, 0.005 or 0.01 s): on a continuous plant its events "
            f"would leave sliver steps, which Drake 1.51.1's CENIC fails on"
        )
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    plant, scene_graph, arm, ball, digits = (
        scene.plant,
        scene.scene_graph,
        scene.arm,
        scene.ball,
        scene.digits,
    )

    # The desired state of the arm's model instance is [q_d; v_d] in actuator order.
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(arm)]
    names = [a.joint().name() for a in actuators]
    ordered = list(JOINT_NAMES) + [d.joint for d in digits]
    if sorted(names) != sorted(ordered):
        raise RuntimeError(f"the arm's actuators {names} are not the joints {ordered}")
    n = len(ordered)
    P = np.zeros((2 * n, 2 * n))  # [arm q, arm v, hand q, hand v] -> [q in actuator order, v]
    for i, joint in enumerate(ordered):
        k = names.index(joint)
        src_q, src_v = (i, 6 + i) if i < 6 else (12 + (i - 6), 12 + (n - 6) + (i - 6))
        P[k, src_q] = 1.0
        P[n + k, src_v] = 1.0
    mux = builder.AddNamedSystem("desired_state_mux", Multiplexer([12, 2 * (n - 6)]))
    # The actuation input's sources (the feedforward, when the scenario has it).
    actuation_terms = []
    if scenario.continuous and CENIC_DESIRED_VELOCITY_WORKAROUND:
        # Drake 1.51.1's CENIC applies a PD actuator's desired velocity with the wrong sign
        # (icf_external_systems_linearizer.cc: bu += -Kp (q0 - qd) - Kd vd, where its own
        # derivation has + Kd vd; still so in Drake 1.56). Measured: the forearm's roll lagged
        # 38 mrad mid-reach, held back by 2 Kd vd = 23 N m. So the plant's PD gets vd = 0 and
        # qd + (Kd / Kp) vd, whose torque -Kp (q - qd) - Kd (v - vd) is the PD's own, in
        # CENIC's linearization and in the plant's. (The first form fed Kd vd to the
        # actuation input; measured: the same runs to 1e-11, 10-20 % slower, as a connected
        # actuation input makes CENIC finite-difference it over all 26 velocities each step.)
        kp = np.array([a.get_controller_gains().p for a in actuators])
        kd = np.array([a.get_controller_gains().d for a in actuators])
        to_plant = np.zeros((2 * n, 2 * n))
        to_plant[:n] = P[:n] + np.diag(kd / kp) @ P[n:]
        P = to_plant
    order = builder.AddNamedSystem("actuator_order", MatrixGain(P))
    builder.Connect(mux.get_output_port(), order.get_input_port())

    sensing = scenario.sensing
    if sensing.mode == "camera":
        camera = builder.AddNamedSystem(
            "ball_camera",
            BallCamera(
                sensing.rate_hz,
                sensing.latency_s,
                sensing.noise_m,
                sensing.dropout,
                scenario.random_seed,
            ),
        )
        builder.Connect(plant.get_state_output_port(ball), camera.get_input_port())
        # The filter models the drag the scenario's air has (none without it).
        k = (
            scenario.drag.k(plant.GetBodyByName("ball", ball).default_mass(), BALL_RADIUS)
            if sensing.filter_drag and scenario.drag.enabled
            else 0.0
        )
        predictor = builder.AddNamedSystem(
            "ball_filter",
            BallFilter(
                FlightModel(k=k),
                sensing.noise_m,
                scenario.control_period_s,
                sensing.min_measurements,
                max_sigma_m=sensing.max_catch_sigma_m,
            ),
        )
        builder.Connect(camera.get_output_port(), predictor.get_input_port())
        replan_tolerance = sensing.replan_tolerance_m
    else:
        sensor = builder.AddNamedSystem("ball_sensor", BallSensor(half_step_velocity(plant)))
        builder.Connect(plant.get_state_output_port(ball), sensor.get_input_port())
        predictor = builder.AddNamedSystem(
            "ball_predictor", BallPredictor(floor_z=scenario.floor_z)
        )
        builder.Connect(sensor.get_output_port(), predictor.get_input_port())
        replan_tolerance = 0.0
    clearance = (
        shared_arm_clearance().path_clearance if scenario.plan.roll_choice == "best" else None
    )
    # Where the motors' limits apply, the planner prefers a catch whose motion stays within them.
    torque_limits = None
    if scenario.apply_torque_limits and scenario.plan.check_torques:
        limits = actuator_limits()
        torque_limits = np.array([limits[name] for name in JOINT_NAMES])
    source = builder.AddNamedSystem(
        "trajectory_source",
        CatchTrajectorySource(
            Q_HOME,
            scenario.plan,
            scenario.ik,
            scenario.control_period_s,
            scenario.arm_joint_limits(),
            clearance,
            replan_tolerance,
            scenario.phases,
            scenario.floor_z,
            torque_limits,
        ),
    )
    builder.Connect(predictor.GetOutputPort("catch"), source.GetInputPort("catch"))
    builder.Connect(source.GetOutputPort("desired_state"), mux.get_input_port(0))
    preshape = scenario.grasp.preshape_fraction
    grasp = builder.AddNamedSystem(
        "grasp",
        GraspSequencer(
            [d.open_rad for d in digits],
            [d.closed_rad + scenario.grasp.squeeze_rad for d in digits],
            [d.open_rad + preshape * (d.closed_rad - d.open_rad) for d in digits],
        ),
    )
    # The hand closes for the catch the arm is going to, not for one it cannot reach, at the
    # times of the scenario's phases (which the plan carries).
    builder.Connect(source.GetOutputPort("plan"), grasp.GetInputPort("plan"))
    builder.Connect(grasp.GetOutputPort("hand_desired_state"), mux.get_input_port(1))
    desired_state = order.get_output_port()
    if scenario.arm_feedforward:
        feedforward = builder.AddNamedSystem("arm_feedforward", ArmFeedforward(Q_HOME, names))
        builder.Connect(source.GetOutputPort("plan"), feedforward.GetInputPort("plan"))
        if scenario.continuous and CENIC_DESIRED_VELOCITY_WORKAROUND:
            # Folded into the desired position as qd + tau_ff / Kp, the same torque before the
            # plant's effort clamp, which acts on the sum either way; on the actuation input
            # CENIC would finite-difference it every step (as above). The digits get none.
            arm_entries = [names.index(j) for j in JOINT_NAMES]
            to_position = np.zeros((2 * n, n))
            to_position[arm_entries, arm_entries] = 1.0 / kp[arm_entries]
            fold = builder.AddNamedSystem("feedforward_to_position", MatrixGain(to_position))
            total = builder.AddNamedSystem("desired_state_sum", Adder(2, 2 * n))
            builder.Connect(feedforward.GetOutputPort("actuation"), fold.get_input_port())
            builder.Connect(desired_state, total.get_input_port(0))
            builder.Connect(fold.get_output_port(), total.get_input_port(1))
            desired_state = total.get_output_port()
        else:
            actuation_terms.append(feedforward.GetOutputPort("actuation"))
    builder.Connect(desired_state, plant.get_desired_state_input_port(arm))
    if len(actuation_terms) == 1:
        builder.Connect(actuation_terms[0], plant.get_actuation_input_port(arm))
    elif actuation_terms:
        adder = builder.AddNamedSystem("actuation_sum", Adder(len(actuation_terms), n))
        for k, term in enumerate(actuation_terms):
            builder.Connect(term, adder.get_input_port(k))
        builder.Connect(adder.get_output_port(), plant.get_actuation_input_port(arm))

    groups = {"palm": [plant.GetBodyByName("palm", arm)]}
    for digit in digits:
        groups[digit.name] = digit.bodies(plant, arm)
    # The arm's other links: a ball that touches them is in the arm's way (the forearm, say).
    hand = {b.index() for bodies in groups.values() for b in bodies}
    groups["arm"] = [plant.get_body(i) for i in plant.GetBodyIndices(arm) if i not in hand]
    monitor = builder.AddNamedSystem(
        "contact_monitor", BallContactMonitor(plant, plant.GetBodyByName("ball", ball), groups)
    )
    builder.Connect(plant.get_contact_results_output_port(), monitor.get_input_port())

    drag_damping = None
    if (
        scenario.drag.enabled
        and scenario.continuous
        and (scenario.drag.on_continuous_plant == "joint_damping")
    ):
        drag_damping = JointDampingDrag(
            plant, plant.GetBodyByName("ball", ball), scenario.drag, BALL_RADIUS
        )
    elif scenario.drag.enabled:
        # Held over each control period on the continuous plant (AirDrag says why).
        hold = scenario.control_period_s if scenario.continuous else None
        drag = builder.AddNamedSystem(
            "air_drag", AirDrag(plant.GetBodyByName("ball", ball), scenario.drag, BALL_RADIUS, hold)
        )
        builder.Connect(plant.get_state_output_port(ball), drag.get_input_port())
        builder.Connect(drag.get_output_port(), plant.get_applied_spatial_force_input_port())

    period = log_period if log_period is not None else scenario.sample_period_s
    loggers = {
        "arm_state": LogVectorOutput(plant.get_state_output_port(arm), builder, period),
        "desired_state": LogVectorOutput(source.GetOutputPort("desired_state"), builder, period),
        "actuation": LogVectorOutput(plant.get_net_actuation_output_port(arm), builder, period),
        "ball_state": LogVectorOutput(plant.get_state_output_port(ball), builder, period),
        "hand_closed": LogVectorOutput(grasp.GetOutputPort("closed"), builder, period),
        "ball_contacts": LogVectorOutput(monitor.get_output_port(), builder, period),
    }
    if scenario.continuous:
        # The arm's net actuation at the end of every integrator step (a per-step publish, and
        # at the initial time), for the torques' peaks: a light joint's torque changes within a
        # millisecond at the impact, and a fixed-rate log samples it at its own phase, whereas
        # the integrator's steps refine where the motion is fast (measured under CENIC: the
        # wrist's closing peak read from the 1 ms log moved 246 % between accuracies, 23 % read
        # from the steps). A discrete plant's steps are the 1 ms log's samples.
        loggers["step_actuation"] = LogVectorOutput(
            plant.get_net_actuation_output_port(arm), builder, {TriggerType.kPerStep}
        )
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")

    if meshcat is not None:
        from pydrake.visualization import AddDefaultVisualization

        AddDefaultVisualization(builder, meshcat)

    diagram = builder.Build()
    diagram.set_name("catchbot")
    return CatchDiagram(
        diagram,
        plant,
        scene_graph,
        arm,
        ball,
        digits,
        predictor,
        source,
        grasp,
        monitor,
        loggers,
        names,
        instance_position_index(plant, arm, JOINT_NAMES),
        instance_position_index(plant, arm, [d.joint for d in digits]),
        camera if sensing.mode == "camera" else None,
        drag_damping,
        scenario.control_period_s,
    )


def instance_position_index(plant, instance, joint_names) -> np.ndarray:
    """Where each named (one-DOF) joint's position is in the instance's position vector (the
    layout of plant.get_state_output_port(instance)'s first half)."""
    marker = np.zeros(plant.num_positions())
    for k, name in enumerate(joint_names):
        marker[plant.GetJointByName(name, instance).position_start()] = k + 1
    in_instance = plant.GetPositionsFromArray(instance, marker)
    return np.array([int(np.flatnonzero(in_instance == k + 1)[0]) for k in range(len(joint_names))])


@dataclasses.dataclass
class HeldScene:
    """The scene alone, its PD holding one arm pose with the hand open (no planning)."""

    diagram: Diagram
    scene: Scene
    context: object  # the diagram's context
    actuator_joints: list[str]

    @property
    def plant_context(self):
        return self.scene.plant.GetMyMutableContextFromRoot(self.context)

    def set_ball(self, p_WBall, v_WBall=(0.0, 0.0, 0.0)) -> None:
        set_ball(self.scene.plant, self.plant_context, self.scene.ball, p_WBall, v_WBall)


def build_held_scene(
    scenario: Scenario, q_arm=Q_HOME, meshcat=None, renderer: bool = False, zero_force: bool = False
) -> HeldScene:
    """The scenario's plant with its PD actuators holding q_arm (and the digits open), for
    tests, benchmarks and pictures. The ball starts at rest on the bin's floor. zero_force:
    wire the plant's applied spatial force input to a constant zero force on the ball (what
    that wiring alone costs an integrator: benchmarks/catch_benchmark.py)."""
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    plant = scene.plant
    if zero_force:
        force = force_at_origin(plant.GetBodyByName("ball", scene.ball).index(), np.zeros(3))
        zero = builder.AddNamedSystem(
            "zero_force", ConstantValueSource(AbstractValue.Make([force]))
        )
        builder.Connect(zero.get_output_port(), plant.get_applied_spatial_force_input_port())
    if renderer:
        from pydrake.geometry import MakeRenderEngineVtk, RenderEngineVtkParams

        scene.scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams()))
    names = [
        plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices(scene.arm)
    ]
    q_d = dict(zip(JOINT_NAMES, q_arm))
    q_d.update({d.joint: d.open_rad for d in scene.digits})
    desired = np.concatenate([[q_d[n] for n in names], np.zeros(len(names))])
    source = builder.AddNamedSystem("held_pose", ConstantVectorSource(desired))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(scene.arm))
    if meshcat is not None:
        from pydrake.visualization import AddDefaultVisualization

        AddDefaultVisualization(builder, meshcat)
    diagram = builder.Build()
    held = HeldScene(diagram, scene, diagram.CreateDefaultContext(), names)
    plant_context = held.plant_context
    for name, q in zip(JOINT_NAMES, q_arm):
        plant.GetJointByName(name, scene.arm).set_angle(plant_context, q)
    set_hand(plant, plant_context, scene.arm, scene.digits, closed=False)
    held.set_ball(load_bin_geometry(scenario).resting_position())
    return held
