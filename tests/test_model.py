"""The SDF models in sdf/: they load, they match the DH kinematics exactly, Table 3.2's masses
and inertias, the actuator and coupler layout, and the hand cages a resting ball when closed."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from pydrake.geometry import QueryObject, Sphere, TriangleSurfaceMesh, VolumeMesh
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    DiscreteContactApproximation,
    DiscreteContactSolver,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import JacobianWrtVariable, JointActuatorIndex
from pydrake.systems.framework import DiagramBuilder

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from catchbot.kinematics import (  # noqa: E402
    ARM_JOINT_LIMITS,
    JOINT_NAMES,
    Q_HOME,
    R_W_T,
    dh_frames,
    forward_kinematics,
    geometric_jacobian,
)

SDF = REPO / "sdf"
GENERATOR = REPO / "tools" / "models" / "make_models.py"
THESIS_DATA = Path(__file__).resolve().parents[1].parent / "shared/reference/thesis_data.yaml"
GENERATED = (
    "catchbot_arm.sdf",
    "ball.sdf",
    "bin.sdf",
    "room.sdf",
    "hand.yaml",
    "bin.yaml",
    "actuator_limits.yaml",
)
ARM_BODIES = (
    "shoulder_link_1",
    "shoulder_link_2",
    "shoulder_link_3",
    "upper_arm",
    "elbow_link",
    "forearm_link",
    "palm",
)
# Table 3.2 name -> body name (the SDFormat frame graph forbids a link and a joint both named
# "forearm", so the link is forearm_link).
TABLE_TO_BODY = {"forearm": "forearm_link"}
HOME_PALM_W = np.array([0.1674, 0.3535, -0.333])  # m, section 5.2.1 via FK, in W


def hand_data() -> dict:
    return yaml.safe_load((SDF / "hand.yaml").read_text())["digits"]


def load_thesis_data() -> dict:
    """thesis_data.yaml. If the whole file does not parse (some of its lists are followed by
    mapping keys at the same indentation, e.g. links: ... total_mass:), read it section by
    section and take the list items of such a section as its value."""
    text = THESIS_DATA.read_text()
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        pass
    data = {}
    for section in re.split(r"(?m)^(?=[A-Za-z_]\w*:)", text):
        try:
            data.update(yaml.safe_load(section) or {})
        except yaml.YAMLError:
            head, *body = section.splitlines()
            items = "\n".join(line for line in body if line.lstrip().startswith("- "))
            data[head.split(":")[0]] = yaml.safe_load(items)
    return data


def thesis_links() -> dict:
    if not THESIS_DATA.exists():
        pytest.skip(f"{THESIS_DATA} not found (it lives in ../shared beside the clone)")
    return {link["name"]: link for link in load_thesis_data()["links"]}


class Scene:
    """Arm (arm_base welded with R_W_T), ball (free), bin and room (welded) in one plant."""

    def __init__(self):
        builder = DiagramBuilder()
        self.plant, self.scene_graph = AddMultibodyPlant(
            MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="lagged"), builder
        )
        plant = self.plant
        parser = Parser(plant)
        parser.SetStrictParsing()  # any parser warning (e.g. an ignored drake:mimic) fails
        (self.arm,) = parser.AddModels(str(SDF / "catchbot_arm.sdf"))
        (self.ball,) = parser.AddModels(str(SDF / "ball.sdf"))
        (self.bin,) = parser.AddModels(str(SDF / "bin.sdf"))
        (self.room,) = parser.AddModels(str(SDF / "room.sdf"))
        plant.WeldFrames(
            plant.world_frame(),
            plant.GetFrameByName("arm_base"),
            RigidTransform(RotationMatrix(R_W_T), np.zeros(3)),
        )
        plant.WeldFrames(
            plant.world_frame(),
            plant.GetFrameByName("bin", self.bin),
            RigidTransform([0.35, 0.35, -1.2]),
        )
        plant.WeldFrames(
            plant.world_frame(),
            plant.GetFrameByName("room", self.room),
            RigidTransform([0.0, 0.0, -1.2]),
        )
        plant.Finalize()
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context = plant.GetMyContextFromRoot(self.context)
        self.base = plant.GetFrameByName("arm_base")
        self.palm = plant.GetFrameByName("palm_frame")
        self.joints = [plant.GetJointByName(n, self.arm) for n in JOINT_NAMES]

    def set_arm(self, q) -> None:
        for joint, qi in zip(self.joints, q, strict=True):
            joint.set_angle(self.plant_context, float(qi))

    def set_hand(self, key: str) -> None:
        """Digits at their open_rad / closed_rad, dependent joints following (as the couplers
        would make them)."""
        for digit in hand_data().values():
            a = digit[key]
            self.plant.GetJointByName(digit["proximal_joint"]).set_angle(self.plant_context, a)
            for name, dep in digit["dependent_joints"].items():
                self.plant.GetJointByName(name).set_angle(self.plant_context, dep["multiplier"] * a)

    def query_object(self) -> QueryObject:
        sg_context = self.scene_graph.GetMyContextFromRoot(self.context)
        return self.scene_graph.get_query_output_port().Eval(sg_context)


@pytest.fixture(scope="module")
def scene() -> Scene:
    return Scene()


def test_plant_is_discrete_sap(scene):
    assert scene.plant.time_step() == 1e-3
    assert scene.plant.get_discrete_contact_solver() == DiscreteContactSolver.kSap


def test_actuators_six_arm_plus_one_per_digit(scene):
    plant = scene.plant
    actuators = [
        plant.get_joint_actuator(JointActuatorIndex(i)) for i in range(plant.num_actuators())
    ]
    joints = [a.joint().name() for a in actuators]
    digits = [d["proximal_joint"] for d in hand_data().values()]
    assert len(actuators) == 11
    assert joints[:6] == list(JOINT_NAMES)
    assert sorted(joints[6:]) == sorted(digits)
    # No <effort> on the actuated joints: no torque limit (Drake 1.51 clamps to any limit).
    assert all(math.isinf(a.effort_limit()) for a in actuators)


def test_dependent_digit_joints_are_coupled_and_unactuated(scene):
    plant = scene.plant
    dependent = {
        name: (d["proximal_joint"], dep["multiplier"])
        for d in hand_data().values()
        for name, dep in d["dependent_joints"].items()
    }
    assert len(dependent) == 9
    assert plant.num_constraints() == len(dependent)  # the couplers are all there is
    actuated = {
        plant.get_joint_actuator(JointActuatorIndex(i)).joint().name()
        for i in range(plant.num_actuators())
    }
    assert not actuated & set(dependent)


def test_mimic_is_dropped_by_a_tamsi_plant():
    """drake:mimic becomes a coupler constraint only if the plant is discrete with SAP (or
    continuous, for the CENIC integrator) when the file is parsed; a TAMSI plant drops them
    with a parser warning. So set the plant's contact approximation before parsing."""
    plant = MultibodyPlant(time_step=1e-3)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kTamsi)
    Parser(plant).AddModels(str(SDF / "catchbot_arm.sdf"))  # not strict: only warns
    assert plant.num_constraints() == 0


def test_arm_joint_limits_are_the_kinematics_limits(scene):
    for joint, lo, hi in zip(
        scene.joints, ARM_JOINT_LIMITS.lower, ARM_JOINT_LIMITS.upper, strict=True
    ):
        assert joint.position_lower_limits()[0] == pytest.approx(lo, abs=1e-12)
        assert joint.position_upper_limits()[0] == pytest.approx(hi, abs=1e-12)


def random_q(rng, n):
    return rng.uniform(ARM_JOINT_LIMITS.lower, ARM_JOINT_LIMITS.upper, size=(n, 6))


def test_drake_joint_positions_are_the_dh_variables(scene):
    rng = np.random.default_rng(20240501)
    worst_p = worst_r = 0.0
    for q in random_q(rng, 1000):
        scene.set_arm(q)
        X = scene.plant.CalcRelativeTransform(scene.plant_context, scene.base, scene.palm)
        X_dh = forward_kinematics(q)
        worst_p = max(worst_p, np.linalg.norm(X.translation() - X_dh[:3, 3]))
        worst_r = max(worst_r, rotation_angle(X.rotation().matrix().T @ X_dh[:3, :3]))
    assert worst_p < 1e-9  # m
    assert worst_r < 1e-9  # rad


def rotation_angle(R: np.ndarray) -> float:
    """Geodesic angle of R (rad), accurate near zero (atan2, not acos)."""
    s = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return math.atan2(s, (np.trace(R) - 1) / 2)


def fd_jacobian(q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """[w; v] of the palm frame in T by central differences of the DH forward kinematics."""
    R = forward_kinematics(q)[:3, :3]
    J = np.zeros((6, 6))
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = h
        Xp, Xm = forward_kinematics(q + dq), forward_kinematics(q - dq)
        W = (Xp[:3, :3] - Xm[:3, :3]) / (2 * h) @ R.T
        J[:3, k] = [W[2, 1], W[0, 2], W[1, 0]]
        J[3:, k] = (Xp[:3, 3] - Xm[:3, 3]) / (2 * h)
    return J


def test_jacobian_matches_dh(scene):
    plant = scene.plant
    cols = [j.velocity_start() for j in scene.joints]
    rng = np.random.default_rng(11)
    for q in random_q(rng, 50):
        scene.set_arm(q)
        J = plant.CalcJacobianSpatialVelocity(
            scene.plant_context,
            JacobianWrtVariable.kV,
            scene.palm,
            np.zeros(3),
            scene.base,
            scene.base,
        )[:, cols]
        np.testing.assert_allclose(J, fd_jacobian(q), atol=1e-6)
        np.testing.assert_allclose(J, geometric_jacobian(q), atol=1e-9)


def body_mass(plant, name: str, model) -> float:
    return plant.GetBodyByName(name, model).default_mass()


def test_link_masses_are_table_3_2(scene):
    links = thesis_links()
    plant = scene.plant
    for table_name in (
        "shoulder_link_1",
        "shoulder_link_2",
        "shoulder_link_3",
        "upper_arm",
        "elbow_link",
        "forearm",
        "palm",
    ):
        body = TABLE_TO_BODY.get(table_name, table_name)
        assert body_mass(plant, body, scene.arm) == pytest.approx(
            links[table_name]["mass"], abs=1e-12
        )
    for digit, d in hand_data().items():
        phalanges = [
            j.replace(digit + "_", "") for j in [d["proximal_joint"], *d["dependent_joints"]]
        ]
        mass = sum(body_mass(plant, f"{digit}_{p}_phalanx", scene.arm) for p in phalanges)
        expected = links["thumb" if digit == "thumb" else "finger"]["mass"]
        assert mass == pytest.approx(expected, abs=1e-12)


def test_link_inertias_are_table_3_2_principal_moments(scene):
    links = thesis_links()
    for table_name in (
        "shoulder_link_1",
        "shoulder_link_2",
        "shoulder_link_3",
        "upper_arm",
        "elbow_link",
        "forearm",
        "palm",
    ):
        body = scene.plant.GetBodyByName(TABLE_TO_BODY.get(table_name, table_name), scene.arm)
        M = body.default_spatial_inertia()
        I_cm = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
        np.testing.assert_allclose(
            np.linalg.eigvalsh(I_cm), sorted(links[table_name]["inertia_xx_yy_zz"]), rtol=1e-9
        )


def test_smallest_moment_is_about_the_link_length(scene):
    """Each moving arm link's smallest principal axis runs from its joint to the next one."""
    F = dh_frames(np.zeros(6))
    rows = [1, 2, 4, 5, 8, 9]
    for i, body_name in enumerate(ARM_BODIES[1:6]):
        X_TB, X_Tn = F[rows[i]], F[rows[i + 1]]
        axis_B = X_TB[:3, :3].T @ (X_Tn[:3, 3] - X_TB[:3, 3])
        body = scene.plant.GetBodyByName(body_name, scene.arm)
        M = body.default_spatial_inertia()
        # COM at the middle of the link.
        np.testing.assert_allclose(M.get_com(), axis_B / 2, atol=1e-12)
        w, V = np.linalg.eigh(M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3())
        assert abs(V[:, 0] @ axis_B) / np.linalg.norm(axis_B) == pytest.approx(1.0, abs=1e-9)


def test_total_mass(scene):
    total = scene.plant.CalcTotalMass(scene.plant_context, [scene.arm])
    assert total == pytest.approx(6.668, abs=1e-3)
    if THESIS_DATA.exists():
        links = thesis_links()
        parts = sum(link["mass"] * link.get("count", 1) for link in links.values())
        assert total == pytest.approx(parts, abs=1e-9)


def test_home_palm_in_world(scene):
    scene.set_arm(Q_HOME)
    X_WP = scene.plant.CalcRelativeTransform(
        scene.plant_context, scene.plant.world_frame(), scene.palm
    )
    np.testing.assert_allclose(X_WP.translation(), HOME_PALM_W, atol=1e-3)
    np.testing.assert_allclose(X_WP.rotation().matrix()[:, 2], [0, 0, 1], atol=1e-9)


def test_generated_files_are_up_to_date(tmp_path):
    subprocess.run(
        [sys.executable, str(GENERATOR), "--out", str(tmp_path)],
        check=True,
        capture_output=True,
        text=True,
    )
    stale = [
        name for name in GENERATED if (tmp_path / name).read_text() != (SDF / name).read_text()
    ]
    assert not stale, f"{stale} differ from tools/models/make_models.py's output: run it and commit"


def test_digit_limits_allow_open_and_closed(scene):
    plant = scene.plant
    for d in hand_data().values():
        angles = (d["open_rad"], d["closed_rad"])
        assert angles[0] < angles[1]
        joints = {d["proximal_joint"]: 1.0}
        joints.update({n: dep["multiplier"] for n, dep in d["dependent_joints"].items()})
        for name, multiplier in joints.items():
            joint = plant.GetJointByName(name, scene.arm)
            for a in angles:
                assert (
                    joint.position_lower_limits()[0]
                    <= multiplier * a
                    <= joint.position_upper_limits()[0]
                ), (name, a)


def test_readme_documents_the_open_and_closed_angles():
    readme = (SDF / "README.md").read_text()
    for digit, d in hand_data().items():
        row = next((line for line in readme.splitlines() if line.startswith(f"| {digit} ")), None)
        assert row is not None, f"no row for {digit} in sdf/README.md"
        assert f"{d['open_rad']:g}" in row and f"{d['closed_rad']:g}" in row, row


def test_self_collisions_filtered_but_ball_collides_with_hand(scene):
    inspector = scene.query_object().inspector()
    plant = scene.plant
    arm_geoms = set()
    for body in plant.GetBodyIndices(scene.arm):
        arm_geoms.update(plant.GetCollisionGeometriesForBody(plant.get_body(body)))
    assert arm_geoms
    pairs = inspector.GetCollisionCandidates()
    assert not [p for p in pairs if p[0] in arm_geoms and p[1] in arm_geoms]
    (ball_geom,) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("ball"))
    hand_bodies = ["palm"] + [
        plant.get_body(b).name()
        for b in plant.GetBodyIndices(scene.arm)
        if plant.get_body(b).name().endswith("_phalanx")
    ]
    assert len(hand_bodies) == 1 + 4 * 3 + 2
    for name in hand_bodies:
        for g in plant.GetCollisionGeometriesForBody(plant.GetBodyByName(name, scene.arm)):
            assert (ball_geom, g) in pairs or (g, ball_geom) in pairs, name


def test_contact_properties_for_both_contact_models(scene):
    inspector = scene.query_object().inspector()
    plant = scene.plant
    for b in plant.GetBodyIndices(scene.arm):
        for g in plant.GetCollisionGeometriesForBody(plant.get_body(b)):
            props = inspector.GetProximityProperties(g)
            # Rigid hydroelastic geometry is represented by a surface mesh, compliant by a
            # volume mesh (compliance_type itself is not bound in Python).
            # The hand is padded (compliant), the arm's links rigid (catchbot.contact).
            mesh = inspector.maybe_get_hydroelastic_mesh(g)
            body = plant.get_body(b).name()
            padded = (body == "palm" or "phalanx" in body) and not (
                inspector.GetName(g).endswith("_bone")
            )  # a digit's bone is rigid
            assert isinstance(mesh, VolumeMesh if padded else TriangleSurfaceMesh), (
                inspector.GetName(g)
            )
            for group, name in (
                ("material", "point_contact_stiffness"),
                ("material", "hunt_crossley_dissipation"),
                ("material", "coulomb_friction"),
            ):
                assert props.HasProperty(group, name), (inspector.GetName(g), name)
    (ball_geom,) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("ball"))
    props = inspector.GetProximityProperties(ball_geom)
    assert isinstance(inspector.maybe_get_hydroelastic_mesh(ball_geom), VolumeMesh)
    assert props.GetProperty("material", "coulomb_friction").dynamic_friction() == 0.3
    assert props.HasProperty("hydroelastic", "hydroelastic_modulus")
    assert props.HasProperty("hydroelastic", "resolution_hint")
    shape = inspector.GetShape(ball_geom)
    assert isinstance(shape, Sphere) and shape.radius() == pytest.approx(0.025)
    assert plant.GetBodyByName("ball").default_mass() == pytest.approx(0.12)


def ball_clearances(scene, centre_W, radius) -> dict:
    """Signed distance (m) from a sphere at centre_W to each hand/arm collision geometry."""
    query = scene.query_object()
    inspector = query.inspector()
    arm_frames = {
        scene.plant.GetBodyFrameIdOrThrow(b) for b in scene.plant.GetBodyIndices(scene.arm)
    }
    return {
        r.id_G: r.distance - radius
        for r in query.ComputeSignedDistanceToPoint(centre_W, 1.0)
        if inspector.GetFrameId(r.id_G) in arm_frames
    }


def fibonacci_directions(n: int) -> np.ndarray:
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    theta = math.pi * (1 + 5**0.5) * i
    return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], 1)


def escape_directions(scene, centre, radius, n=150) -> list[np.ndarray]:
    """Directions (world) along which a sphere at centre can translate 0.12 m without pushing
    more than 1 mm further into any arm geometry than it starts."""
    d0 = ball_clearances(scene, centre, radius)
    escapes = []
    for u in fibonacci_directions(n):
        for s in np.arange(0.002, 0.12, 0.002):
            d = ball_clearances(scene, centre + s * u, radius)
            if any(v < min(d0[g], 0.0) - 0.001 for g, v in d.items()):
                break  # blocked
        else:
            escapes.append(u)
    return escapes


def test_closed_hand_cages_a_resting_ball(scene):
    """At home with the digits closed, a 50 mm ball resting on the palm (centre at the palm
    frame's origin) is barely touched (< 5 mm penetration; by design none) and cannot be
    translated out along any straight line without running into the hand. With the hand open
    it can (the negative control)."""
    (ball_geom,) = scene.plant.GetCollisionGeometriesForBody(scene.plant.GetBodyByName("ball"))
    radius = scene.query_object().inspector().GetShape(ball_geom).radius()
    scene.set_arm(Q_HOME)
    X_WP = scene.plant.CalcRelativeTransform(
        scene.plant_context, scene.plant.world_frame(), scene.palm
    )
    centre = X_WP.translation()

    scene.set_hand("open_rad")
    assert min(ball_clearances(scene, centre, radius).values()) > -1e-9  # on the palm, free
    open_escapes = escape_directions(scene, centre, radius)
    assert any(u @ X_WP.rotation().col(2) > 0.99 for u in open_escapes)  # straight up

    scene.set_hand("closed_rad")
    assert min(ball_clearances(scene, centre, radius).values()) > -0.005
    escapes = [X_WP.rotation().inverse() @ u for u in escape_directions(scene, centre, radius)]
    assert not escapes, f"straight escape directions (palm frame): {np.round(escapes, 2)}"


def test_the_models_are_the_package_data_of_catchbot_models():
    """A worker that has only `pip install`ed catchbot finds the models: they are the package
    data of catchbot.models (pyproject.toml maps it to sdf/), and the diagram loads them from
    there. (A wheel built from the repository holds them as catchbot/models/*.)"""
    from importlib.resources import files

    from catchbot.arm_model import MODELS_DIR, model_path

    packaged = {
        p.name
        for p in Path(str(files("catchbot.models"))).iterdir()
        if p.suffix in (".sdf", ".yaml")
    }
    assert packaged == {p.name for p in SDF.iterdir() if p.suffix in (".sdf", ".yaml")}
    assert Path(model_path("catchbot_arm.sdf")).parent == MODELS_DIR
    with pytest.raises(FileNotFoundError, match="package data"):
        model_path("no_such_model.sdf")
