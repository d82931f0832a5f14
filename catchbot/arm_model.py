"""The models as package data: where the SDFs are (catchbot.models, sdf/ in a checkout), what
their YAML companions say (the hand's digits, the bin's inside, the motors' torque limits), and
the helpers that pose the arm, the hand and the ball in a plant. No systems."""

import dataclasses
import functools
import math
from importlib.resources import files
from pathlib import Path

import numpy as np
import yaml
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, PdControllerGains, RevoluteJoint

from catchbot.kinematics import R_W_T
from catchbot.metrics import BinGeometry


def _models_dir() -> Path:
    """The models' folder: the installed package data of catchbot.models (sdf/ of the
    repository in an editable install)."""
    return Path(str(files("catchbot.models")))


MODELS_DIR = _models_dir()


def bin_dimensions() -> dict:
    """The bin's inside, walls and liner (m; sdf/bin.yaml, written with sdf/bin.sdf by
    tools/models/make_models.py)."""
    return yaml.safe_load(Path(model_path("bin.yaml")).read_text())


def load_bin_geometry(bin_position) -> BinGeometry:
    """The bin welded at bin_position (m, W; Scenario.bin_position) and its inside, for the
    in-the-bin verdict."""
    data = bin_dimensions()
    return BinGeometry(
        np.asarray(bin_position, dtype=float),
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
    """The digits as documented in sdf/hand.yaml (written by tools/models/make_models.py)."""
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


def half_step_velocity(plant) -> np.ndarray:
    """g h / 2 (m/s, in W): the free flight's velocity change over half a time step."""
    return 0.5 * plant.time_step() * np.asarray(plant.gravity_field().gravity_vector())


def set_ball(plant, plant_context, ball, p_WBall, v_WBall=(0.0, 0.0, 0.0)) -> None:
    """The ball (model instance `ball`) at p_WBall (m), moving at v_WBall (m/s), not spinning."""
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


def hand_bodies(plant, arm) -> list:
    """The palm and every phalanx."""
    bodies = [plant.GetBodyByName("palm", arm)]
    for digit in load_hand():
        bodies += digit.bodies(plant, arm)
    return bodies


def weld_arm(plant, arm, parent=None) -> None:
    """The arm's base frame (the thesis's T) at the world's origin, y up (R_W_T); or at the
    origin of `parent` (the turning body's frame, at the shoulder: add_body with a waist)."""
    plant.WeldFrames(
        plant.world_frame() if parent is None else parent,
        plant.GetFrameByName("arm_base", arm),
        RigidTransform(RotationMatrix(R_W_T), np.zeros(3)),
    )


#: The arm's bodies that lie against the body in a person (the shoulder's links, the upper arm):
#: they do not collide with it (sdf/body.sdf; tools/models/body_model.py).
BODY_ADJACENT_LINKS = ("shoulder_link_1", "shoulder_link_2", "shoulder_link_3", "upper_arm")


def add_body(plant, parser, waist_limit_rad: float = 0.0):
    """Adds the body the arm belongs to (sdf/body.sdf: torso to the hips, neck, head) at the
    shoulder, and returns its model instance: welded, or with waist_limit_rad > 0 on a revolute
    joint ``waist_yaw`` about the vertical axis through the SDF's ``waist`` frame, within that
    range either way (its actuator: add_waist_actuator). Call declare_body_filters once the
    plant's geometry is registered (after Finalize)."""
    body = parser.AddModels(model_path("body.sdf"))[0]
    frame = plant.GetFrameByName("body", body)
    if waist_limit_rad <= 0.0:
        plant.WeldFrames(plant.world_frame(), frame, RigidTransform())
        return body
    waist = plant.GetFrameByName("waist", body)
    X_BW = waist.GetFixedPoseInBodyFrame()  # the body's frame is at the world's origin
    axis = plant.AddFrame(FixedOffsetFrame("waist_axis", plant.world_frame(), X_BW))
    plant.AddJoint(
        RevoluteJoint("waist_yaw", axis, waist, [0.0, 0.0, 1.0], -waist_limit_rad, waist_limit_rad)
    )
    return body


def add_waist_actuator(plant, kp: float, kd: float, effort_limit: float = math.inf) -> None:
    """The waist joint's PD-controlled actuator (N m/rad, N m s/rad, N m)."""
    joint = plant.GetJointByName("waist_yaw")
    actuator = plant.AddJointActuator("waist_yaw", joint, effort_limit)
    actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))


@functools.lru_cache(maxsize=1)
def waist_axis_x() -> float:
    """x_W (m) of the waist's vertical axis (sdf/body.sdf's ``waist`` frame: the midline)."""
    plant = MultibodyPlant(0.0)
    body = Parser(plant).AddModels(model_path("body.sdf"))[0]
    return float(plant.GetFrameByName("waist", body).GetFixedPoseInBodyFrame().translation()[0])


def body_geometries(plant, body) -> list:
    """The body's collision geometries."""
    return list(plant.GetCollisionGeometriesForBody(plant.GetBodyByName("body", body)))


def declare_body_filters(plant, scene_graph, arm, body) -> None:
    """The shoulder's links and the upper arm do not collide with the body (BODY_ADJACENT_LINKS);
    the elbow, forearm and hand do."""
    adjacent = [
        g
        for name in BODY_ADJACENT_LINKS
        for g in plant.GetCollisionGeometriesForBody(plant.GetBodyByName(name, arm))
    ]
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeBetween(
            GeometrySet(adjacent), GeometrySet(body_geometries(plant, body))
        )
    )


def instance_position_index(plant, instance, joint_names) -> np.ndarray:
    """Where each named (one-DOF) joint's position is in the instance's position vector (the
    layout of plant.get_state_output_port(instance)'s first half)."""
    marker = np.zeros(plant.num_positions())
    for k, name in enumerate(joint_names):
        marker[plant.GetJointByName(name, instance).position_start()] = k + 1
    in_instance = plant.GetPositionsFromArray(instance, marker)
    return np.array([int(np.flatnonzero(in_instance == k + 1)[0]) for k in range(len(joint_names))])


def digit_bases_P(scene) -> np.ndarray:
    """(n, 2) m: each digit's base (its proximal joint's frame) in the palm plane, x_P and y_P
    from the palm frame's origin (where a caught ball's centre meets the palm), in the model's
    digit order."""
    plant = scene.plant
    context = plant.CreateDefaultContext()
    palm = plant.GetFrameByName("palm_frame", scene.arm)
    return np.array(
        [
            plant.CalcRelativeTransform(
                context, palm, plant.GetJointByName(d.joint, scene.arm).frame_on_parent()
            ).translation()[:2]
            for d in scene.digits
        ]
    )
