"""The station: a scenario's plant and scene graph (the room, the arm with its PD actuators, the
ball, the bin on its stand), added to a DiagramBuilder with its ports named (Scene.ports), so a
user can wire their own controller or sensor to it; and the scene holding one arm pose.

CENIC needs the plant as a direct child of the simulated diagram, named "plant", so the station
is added to the caller's builder rather than built as a sub-diagram."""

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    Box,
    CollisionFilterDeclaration,
    GeometrySet,
    MakeRenderEngineVtk,
    RenderEngineVtkParams,
    RoleAssign,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    ConstantValueSource,
    ConstantVectorSource,
)
from pydrake.visualization import AddDefaultVisualization

from catchbot.arm_model import (
    Digit,
    actuator_limits,
    add_body,
    add_waist_actuator,
    bin_dimensions,
    declare_body_filters,
    digit_bones,
    hand_bodies,
    load_bin_geometry,
    load_hand,
    model_path,
    set_ball,
    set_hand,
    waist_axis_x,
    weld_arm,
)
from catchbot.contact import MATERIALS
from catchbot.drag import force_at_origin
from catchbot.kinematics import ARM_JOINT_LIMITS, JOINT_NAMES, Q_HOME
from catchbot.planning.waist import WaistDrive
from catchbot.scenario import Scenario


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
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeBetween(
            GeometrySet(digit_bones(plant, scene_graph, arm)),
            GeometrySet(scene_graph.model_inspector().GetAllGeometryIds()),
        )
    )


def _add_bin_stand(plant, bin_, scenario: Scenario) -> None:
    """A stand under the bin, from the underside of its floor down to the room's floor, so that
    the bin stands on something wherever the scenario puts it (its size is the scenario's)."""
    data = bin_dimensions()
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


@dataclasses.dataclass(frozen=True)
class Scene:
    """The plant and scene graph of a scenario: the room, the arm (PD gains set), the ball and
    the bin, finalized; and the station's ports by name (``port``).

    Inputs: ``arm.desired_state`` [q_d; v_d] of the arm instance's actuators (rad, rad/s, in
    actuator order: ``actuator_joints``), which drive the plant's PD actuators;
    ``arm.actuation`` (N m, added to the PD's torque); ``applied_spatial_force``. Outputs:
    ``arm.state``, ``ball.state`` (the free ball: [quat, p_WBall, w_WBall, v_WBall]),
    ``arm.net_actuation``, ``contact_results``, ``body_poses``, ``query_object``. With a waist
    (Scenario.waist) also ``body.desired_state`` [yaw_d; yaw'_d] in and ``body.state`` out."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    arm: object  # ModelInstanceIndex
    ball: object
    digits: tuple[Digit, ...]
    body: object = None  # ModelInstanceIndex of the body (scenario.has_body), else None

    @property
    def has_waist(self) -> bool:
        """Whether the body turns at the waist (its joint is actuated)."""
        return self.body is not None and self.plant.num_actuators(self.body) > 0

    @property
    def actuator_joints(self) -> list[str]:
        """The joint of each of the arm instance's actuators, in actuator order."""
        plant = self.plant
        return [
            plant.get_joint_actuator(i).joint().name()
            for i in plant.GetJointActuatorIndices(self.arm)
        ]

    def port(self, name: str):
        """The station's input or output port `name` (see the class docstring)."""
        plant, arm, ball = self.plant, self.arm, self.ball
        ports = {
            "arm.desired_state": lambda: plant.get_desired_state_input_port(arm),
            "arm.actuation": lambda: plant.get_actuation_input_port(arm),
            "applied_spatial_force": plant.get_applied_spatial_force_input_port,
            "arm.state": lambda: plant.get_state_output_port(arm),
            # A scenario with a waist: its joint's [q_d; v_d] in, [q; v] out.
            "body.desired_state": lambda: plant.get_desired_state_input_port(self.body),
            "body.state": lambda: plant.get_state_output_port(self.body),
            "ball.state": lambda: plant.get_state_output_port(ball),
            "arm.net_actuation": lambda: plant.get_net_actuation_output_port(arm),
            "contact_results": plant.get_contact_results_output_port,
            "body_poses": plant.get_body_poses_output_port,
            "query_object": self.scene_graph.get_query_output_port,
        }
        if name not in ports:
            raise KeyError(f"the station has no port {name!r}; it has {sorted(ports)}")
        return ports[name]()


STATION_INPUTS = ("arm.desired_state", "arm.actuation", "applied_spatial_force")
STATION_OUTPUTS = (
    "arm.state",
    "ball.state",
    "arm.net_actuation",
    "contact_results",
    "body_poses",
    "query_object",
)


def build_station(scenario: Scenario, meshcat=None) -> tuple[Diagram, Scene]:
    """The station alone as a Diagram whose ports are the Scene's, exported by name, for a user's
    own controller or sensor (as Drake's hardware_sim's station). A continuous plant under CENIC
    must be simulated with the plant as a direct child: wire a controller into the builder after
    add_scene(builder, scenario) instead of nesting this diagram."""
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    waist = scene.has_waist
    for name in STATION_INPUTS + (("body.desired_state",) if waist else ()):
        builder.ExportInput(scene.port(name), name)
    for name in STATION_OUTPUTS + (("body.state",) if waist else ()):
        builder.ExportOutput(scene.port(name), name)
    if meshcat is not None:
        AddDefaultVisualization(builder, meshcat)
    diagram = builder.Build()
    diagram.set_name("catchbot_station")
    return diagram, scene


def add_scene(builder: DiagramBuilder, scenario: Scenario) -> Scene:
    """Adds the scenario's plant and scene graph to builder: the room, the arm, the ball, the
    bin and, with scenario.has_body, the body the arm belongs to."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config(), builder)
    parser = Parser(plant)
    arm = parser.AddModels(model_path("catchbot_arm.sdf"))[0]
    ball = parser.AddModels(model_path("ball.sdf"))[0]
    bin_ = parser.AddModels(model_path("bin.sdf"))[0]
    room = parser.AddModels(model_path("room.sdf"))[0]
    waist = scenario.waist if scenario.has_waist else None
    if waist is None:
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
    body = None
    if scenario.has_body:
        body = add_body(plant, parser, math.radians(waist.limit_deg) if waist else 0.0)
    if waist is not None:  # the arm on the body, which turns at the waist
        weld_arm(plant, arm, plant.GetFrameByName("body", body))
        limit = waist.effort_limit if scenario.apply_torque_limits else math.inf
        add_waist_actuator(plant, waist.kp, waist.kd, limit)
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
    if body is not None:
        declare_body_filters(plant, scene_graph, arm, body)
    return Scene(plant, scene_graph, arm, ball, tuple(digits), body)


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
        scene.scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams()))
    names = scene.actuator_joints
    q_d = dict(zip(JOINT_NAMES, q_arm))
    q_d.update({d.joint: d.open_rad for d in scene.digits})
    desired = np.concatenate([[q_d[n] for n in names], np.zeros(len(names))])
    source = builder.AddNamedSystem("held_pose", ConstantVectorSource(desired))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(scene.arm))
    if scene.has_waist:  # the waist held at 0
        waist = builder.AddNamedSystem("held_waist", ConstantVectorSource(np.zeros(2)))
        builder.Connect(waist.get_output_port(), scene.port("body.desired_state"))
    if meshcat is not None:
        AddDefaultVisualization(builder, meshcat)
    diagram = builder.Build()
    held = HeldScene(diagram, scene, diagram.CreateDefaultContext(), names)
    plant_context = held.plant_context
    for name, q in zip(JOINT_NAMES, q_arm):
        plant.GetJointByName(name, scene.arm).set_angle(plant_context, q)
    set_hand(plant, plant_context, scene.arm, scene.digits, closed=False)
    held.set_ball(load_bin_geometry(scenario.bin_position).resting_position())
    return held


def waist_drive(scene: Scene, scenario: Scenario, fold_velocity: bool) -> WaistDrive | None:
    """The trajectory source's WaistDrive for a scenario with a waist (None without one): the
    waist's axis, and its own entry of the plant's mass matrix (kg m^2) with the arm at Q_HOME,
    the inertia its feedforward turns."""
    if not scenario.has_waist:
        return None
    plant = scene.plant
    context = plant.CreateDefaultContext()
    for name, q in zip(JOINT_NAMES, Q_HOME):
        plant.GetJointByName(name, scene.arm).set_angle(context, q)
    k = plant.GetJointByName("waist_yaw").velocity_start()
    inertia = float(plant.CalcMassMatrix(context)[k, k])
    return WaistDrive(scenario.waist, waist_axis_x(), inertia, fold_velocity)
