"""The thesis's arm kinematics: Denavit-Hartenberg table, forward kinematics, ZXZ Euler angles
and inverse kinematics. numpy, and Drake's RotationMatrix for angle-axis; no Drake systems.

Everything here is expressed in the thesis frame T (the DH base, y up), which the SDF model
exposes as the frame ``arm_base``. Joint positions q are the DH variables q1..q6 of Table 5.1,
identical to Drake's joint positions of the model ``sdf/catchbot_arm.sdf``.

Two inverse-kinematics methods share one interface (:func:`solve_ik`):

- ``"thesis"``: the thesis's own method, reproduced on purpose (section 5.1.2, Appendix A):
  Newton-Raphson on the residual (ZXZ Euler angles, palm position) with a forward-difference
  Jacobian of step 0.12 rad. Its only changes are those that make it well defined: angle residuals
  are wrapped to (-pi, pi], the stopping test uses the largest *absolute* residual (Appendix A's
  ``tcheck`` takes the largest signed one), and it stops with a status after ``max_iterations``
  or when the joints run away instead of looping forever.
- ``"robust"``: damped least squares on the exact geometric Jacobian with the pose error in
  SE(3) (position error and the rotation vector of R_desired R^T), a bounded step, joint limits
  respected by projection, and a clear status when the target cannot be reached.
"""

import dataclasses
import enum
import math

import numpy as np
from pydrake.math import RotationMatrix

# ---------------------------------------------------------------------------------------------
# The DH table (Table 5.1 / Appendix A f()).


@dataclasses.dataclass(frozen=True)
class DhRow:
    """One row of a standard DH table: T = Rz(theta) Tz(d) Tx(a) Rx(alpha) (eq. 5.1).

    ``joint`` is the index (0..5) of the joint variable that is theta, or None when theta is the
    fixed value ``theta`` (rad)."""

    a: float  # m
    alpha: float  # rad
    d: float  # m
    theta: float  # rad; fixed value, or the offset added to the joint variable (always 0 here)
    joint: int | None = None


_deg = math.radians

#: Table 5.1, rows in chain order. The a of the fourth row is Appendix A's 0.04743165 m
#: (Table 5.1 rounds it to 0.0474).
DH_TABLE: tuple[DhRow, ...] = (
    DhRow(0.0, _deg(90), 0.0, _deg(90)),  # fixed: T base to shoulder
    DhRow(0.0, _deg(90), 0.12, 0.0, joint=0),  # q1 Shoulder 1
    DhRow(0.09, _deg(0), 0.0075, 0.0, joint=1),  # q2 Shoulder 2
    DhRow(0.04743165, _deg(-90), 0.0, _deg(-90)),  # fixed offset
    DhRow(0.0, _deg(-90), 0.231, 0.0, joint=2),  # q3 Shoulder 3 (about the upper arm)
    DhRow(0.012, _deg(0), 0.0, 0.0, joint=3),  # q4 Elbow
    DhRow(0.061, _deg(0), 0.0, _deg(90)),  # fixed offset
    DhRow(0.0, _deg(-90), 0.0, _deg(-90)),  # fixed offset
    DhRow(0.0, _deg(90), 0.19, 0.0, joint=4),  # q5 Forearm (about the forearm)
    DhRow(0.095, _deg(-90), 0.0, 0.0, joint=5),  # q6 Wrist; the last frame is the palm frame
)

#: m: no palm position is further than this from the shoulder (W's and T's origin): the sum of
#: the DH rows' offsets (the triangle inequality along the chain). A point beyond it is out of
#: reach whatever the joints; the planner says so without trying.
MAX_REACH_M = float(sum(math.hypot(row.a, row.d) for row in DH_TABLE))

JOINT_NAMES: tuple[str, ...] = (
    "shoulder_1",
    "shoulder_2",
    "shoulder_3",
    "elbow",
    "forearm",
    "wrist",
)
NUM_JOINTS = 6

#: Section 5.2.1 / Appendix A: upper arm vertical, forearm horizontal, palm up.
Q_HOME = np.array([0.0, math.pi, -math.pi / 2, -math.pi / 2, 0.0, math.pi / 2])

#: Rotation of the thesis frame T in the world W (z up): x_W = x_T, y_W = -z_T, z_W = y_T.
R_W_T = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def dh_transform(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """The 4x4 homogeneous transform of one DH row (eq. 5.1)."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def row_transform(row: DhRow, q: np.ndarray) -> np.ndarray:
    theta = row.theta + (q[row.joint] if row.joint is not None else 0.0)
    return dh_transform(row.a, row.alpha, row.d, theta)


def dh_frames(q: np.ndarray) -> list[np.ndarray]:
    """X_T_Fi for i = 0..len(DH_TABLE): frame 0 is T itself, the last is the palm frame."""
    frames = [np.eye(4)]
    for row in DH_TABLE:
        frames.append(frames[-1] @ row_transform(row, q))
    return frames


def _constant_factors() -> tuple[np.ndarray, ...]:
    """A0..A6 with X_TP(q) = A0 Rz(q1) A1 Rz(q2) A2 ... Rz(q6) A6: the table with the fixed rows
    multiplied out once, so that forward kinematics costs six rotations and seven products."""
    factors = [np.eye(4)]
    for row in DH_TABLE:
        if row.joint is None:
            factors[-1] = factors[-1] @ dh_transform(row.a, row.alpha, row.d, row.theta)
        else:
            factors[-1] = factors[-1] @ _rz4(row.theta)
            factors.append(dh_transform(row.a, row.alpha, row.d, 0.0))
    return tuple(factors)


def _rz4(theta: float) -> np.ndarray:
    X = np.eye(4)
    X[:3, :3] = _rz(theta)
    return X


def _joint_frames(q, count: int = NUM_JOINTS, prefix=()) -> tuple[list[np.ndarray], np.ndarray]:
    """The frames whose z axes are the first `count` joint axes (before each joint's rotation),
    and the frame after the last of them: X_TP for all six. prefix: the first frames of the
    list, when the caller has them (frame k depends on q[:k] only: those of a q that differs
    from this one from joint len(prefix) - 1 on are the same numbers); the chain goes on from
    the last of them."""
    frames = list(prefix[:-1])
    X = prefix[-1] if len(prefix) else _FACTORS[0]
    for k in range(len(frames), count):
        frames.append(X)
        c, s = math.cos(q[k]), math.sin(q[k])
        Xr = X.copy()
        Xr[:, 0] = c * X[:, 0] + s * X[:, 1]
        Xr[:, 1] = c * X[:, 1] - s * X[:, 0]
        X = Xr @ _FACTORS[k + 1]
    return frames, X


def joint_frames(q: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
    """(the frames whose z axes are the six joint axes, X_TP): what forward_kinematics and
    geometric_jacobian_of_frames are computed from, for a caller that needs both at one q."""
    return _joint_frames(np.asarray(q, dtype=float))


def forward_kinematics(q: np.ndarray) -> np.ndarray:
    """X_TP: the 4x4 pose of the palm frame P in the thesis frame T for joint positions q (rad).

    The same product as :func:`dh_frames` (a test checks it), evaluated with the fixed rows
    multiplied out in advance."""
    return _joint_frames(q)[1]


def forward_kinematics_batch(q: np.ndarray) -> np.ndarray:
    """X_TP (N, 4, 4) for joint positions q (N, 6): forward_kinematics of each row, the products
    done on all rows at once (a run's metrics take the palm's pose at every sample)."""
    q = np.asarray(q, dtype=float).reshape(-1, NUM_JOINTS)
    X = np.repeat(_FACTORS[0][None], len(q), axis=0)
    for k in range(NUM_JOINTS):
        c, s = np.cos(q[:, k])[:, None], np.sin(q[:, k])[:, None]
        Xr = X.copy()
        Xr[:, :, 0] = c * X[:, :, 0] + s * X[:, :, 1]
        Xr[:, :, 1] = c * X[:, :, 1] - s * X[:, :, 0]
        X = Xr @ _FACTORS[k + 1]
    return X


def _jacobian_from_frames(frames: list[np.ndarray], X: np.ndarray) -> np.ndarray:
    # A DH joint turns about the z axis of the frame before its row.
    z = np.array([F[:3, 2] for F in frames])  # (6, 3)
    r = X[:3, 3] - np.array([F[:3, 3] for F in frames])
    v = np.column_stack(
        [
            z[:, 1] * r[:, 2] - z[:, 2] * r[:, 1],
            z[:, 2] * r[:, 0] - z[:, 0] * r[:, 2],
            z[:, 0] * r[:, 1] - z[:, 1] * r[:, 0],
        ]
    )
    return np.vstack([z.T, v.T])


def geometric_jacobian(q: np.ndarray) -> np.ndarray:
    """J (6x6) with [w_TP; v_TP] = J qdot, expressed in T, v of the palm frame's origin.

    Rows 0-2 angular, rows 3-5 translational (Drake's spatial-velocity order)."""
    return _jacobian_from_frames(*_joint_frames(np.asarray(q, dtype=float)))


def geometric_jacobian_of_frames(frames: list[np.ndarray], X_TP: np.ndarray) -> np.ndarray:
    """geometric_jacobian(q) from joint_frames(q)."""
    return _jacobian_from_frames(frames, X_TP)


_FACTORS = _constant_factors()


# ---------------------------------------------------------------------------------------------
# ZXZ Euler angles exactly as Appendix A's f() codes them.


def euler_from_rotation(R: np.ndarray) -> np.ndarray:
    """(theta, phi, gamma) of Appendix A f(): theta = acos(R33), phi = atan2(R31, R32),
    gamma = atan2(R13, R23) (rad). The order is the thesis's (its posRot[0..2]).

    Note that f()'s alternative branch for R33 = 0 (eq. 5.5-5.7) can never run (its test is
    ``|cos(theta)| >= 0``), so it is not reproduced. The angles are singular where
    R33 = +-1 (palm normal along z_T)."""
    theta = math.acos(max(-1.0, min(1.0, R[2, 2])))
    phi = math.atan2(R[2, 0], R[2, 1])
    gamma = math.atan2(R[0, 2], R[1, 2])
    return np.array([theta, phi, gamma])


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_from_euler(euler: np.ndarray) -> np.ndarray:
    """Inverse of :func:`euler_from_rotation`: R = Rz(pi - gamma) Rx(theta) Rz(phi).

    (With R = Rz(a) Rx(theta) Rz(b): R31 = sin(theta) sin(b), R32 = sin(theta) cos(b),
    R13 = sin(a) sin(theta), R23 = -cos(a) sin(theta); hence b = phi and a = pi - gamma.)"""
    theta, phi, gamma = euler
    return _rz(math.pi - gamma) @ _rx(theta) @ _rz(phi)


def wrap_angle(a):
    """Wrap angle(s) to [-pi, pi)."""
    return (np.asarray(a) + math.pi) % (2.0 * math.pi) - math.pi


def pose_to_task(X: np.ndarray) -> np.ndarray:
    """The thesis's six task-space components (theta, phi, gamma, px, py, pz) of a pose in T."""
    return np.concatenate([euler_from_rotation(X[:3, :3]), X[:3, 3]])


def task_to_pose(x: np.ndarray) -> np.ndarray:
    X = np.eye(4)
    X[:3, :3] = rotation_from_euler(x[:3])
    X[:3, 3] = x[3:]
    return X


def thesis_residual(q: np.ndarray, x_desired: np.ndarray) -> np.ndarray:
    """Appendix A f(q, posRot): current minus desired task components, angles wrapped."""
    f = pose_to_task(forward_kinematics(q)) - x_desired
    f[:3] = wrap_angle(f[:3])
    return f


# ---------------------------------------------------------------------------------------------
# Joint limits.


@dataclasses.dataclass(frozen=True)
class JointLimits:
    """Position limits (rad) of the six arm joints, in joint order."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]

    def contains(self, q: np.ndarray, margin: float = 0.0) -> bool:
        q = np.asarray(q)
        return bool(
            np.all(q >= np.asarray(self.lower) - margin)
            and np.all(q <= np.asarray(self.upper) + margin)
        )

    def clip(self, q: np.ndarray) -> np.ndarray:
        return np.clip(q, self.lower, self.upper)


#: The human arm's ranges of motion (deg) at the elbow, the forearm and the wrist: the AAOS's
#: values (American Academy of Orthopaedic Surgeons, "Joint motion: method of measuring and
#: recording", 1965) as Norkin & White tabulate them beside measured means (Measurement of Joint
#: Motion: A Guide to Goniometry, 5th ed., F.A. Davis 2016, Table A.1): elbow flexion 0-150,
#: pronation 80, supination 80, wrist flexion 80, extension 70. Supination is allowed 90 here: the
#: thesis's home pose (palm up, the elbow at 90 deg, section 5.2.1) is 90 deg of supination, and
#: the measured means of that table reach 96. Angles as :func:`anatomical_angles` measures them.
HUMAN_RANGES_DEG: dict[str, tuple[float, float]] = {
    "elbow_flexion": (0.0, 150.0),
    "forearm_supination": (-80.0, 90.0),  # negative: pronation
    "wrist_extension": (-80.0, 70.0),  # negative: flexion
}


def anatomical_angles(q: np.ndarray) -> dict[str, float]:
    """The clinical angles (deg) of the elbow, forearm and wrist at arm joints q, measured on the
    geometry of the DH frames: elbow flexion, the angle between the upper arm and the forearm
    about the elbow's axis (0 straight, negative past straight); forearm supination, the palm
    normal's turn about the forearm from facing the body's midline (thumb up; the thesis's
    palm-up home is 90); wrist extension, the turn of the hand's long axis (x_P) back from the
    forearm's line (0 in line, negative: flexion). The elbow's axis (z of DH frame 5) gives
    flexion its sign and the midline its way, so both hold with the elbow straight and past
    it (as shoulder_angles' rotation does)."""
    frames = dh_frames(q)
    p = [f[:3, 3] for f in frames]
    upper, fore = p[5] - p[4], p[9] - p[8]
    fore_axis = fore / np.linalg.norm(fore)
    elbow_axis = frames[5][:3, 2]  # upper x fore points along it where the elbow is bent
    x_P, z_P = frames[10][:3, 0], frames[10][:3, 2]
    flexion = math.atan2(float(_cross3(upper, fore) @ elbow_axis), float(upper @ fore))
    midline = -elbow_axis  # the palm's way at thumb-up
    normal = z_P - fore_axis * float(fore_axis @ z_P)
    supination = math.atan2(float(_cross3(midline, normal) @ fore_axis), float(midline @ normal))
    extension = math.atan2(float(fore_axis @ z_P), float(fore_axis @ x_P))
    return {
        "elbow_flexion": math.degrees(flexion),
        "forearm_supination": math.degrees(supination),
        "wrist_extension": math.degrees(extension),
    }


#: The shoulder's ranges (deg), the American Academy of Orthopaedic Surgeons' values (the same
#: source as HUMAN_RANGES_DEG): flexion and abduction 0-180, extension 0-60, medial (internal)
#: rotation 0-70, lateral (external) rotation 0-90.
SHOULDER_RANGES_DEG: dict[str, float] = {
    "flexion": 180.0,
    "abduction": 180.0,
    "extension": 60.0,
    "internal_rotation": 70.0,
    "external_rotation": 90.0,
}


def shoulder_angles(q: np.ndarray, frames=None) -> dict[str, float]:
    """The shoulder's clinical angles (deg) at arm joints q, measured on the DH frames' geometry
    in W (up +z, forward +y, the arm's side +x): `elevation`, the upper arm's angle from hanging
    down; `plane`, the plane it is raised in (0 sideways: abduction; 90 forward: flexion; -90
    backward: extension; nan when hanging); `rotation`, the forearm's turn about the upper arm
    from where it would point had the arm been raised from hanging with the forearm forward,
    along the great circle (the clinical test's neutral at 90 deg of abduction), internal
    positive (the hand towards the body).

    The rotation is the upper arm's own, so it is measured on the elbow's axis (z of DH frame
    5, perpendicular to the upper arm), not on the forearm: the forearm's direction about the
    upper arm is (elbow axis) x (upper arm) wherever the elbow is bent (tests check it), and the
    axis keeps it with the elbow straight, where the forearm's direction gives none, and past
    straight, where it flips by 180 deg (a compliant joint limit lets a run go there).
    frames: joint_frames(q)[0], if the caller has them (the same numbers)."""
    upper, elbow_axis = _shoulder_axes(q, frames)
    return shoulder_angles_of(upper, _cross3(elbow_axis, upper))


def _shoulder_axes(q, frames=None) -> tuple[np.ndarray, np.ndarray]:
    """The upper arm's direction (shoulder 3's axis, towards the elbow) and the elbow's axis,
    unit vectors in W: the joint frames up to the elbow's (those of joint_frames(q), if
    given: the same numbers)."""
    frames = shoulder_frames(q) if frames is None else frames
    return R_W_T @ frames[2][:3, 2], R_W_T @ frames[3][:3, 2]


def shoulder_frames(q, prefix=()) -> list[np.ndarray]:
    """The first four of joint_frames(q)'s frames (the shoulder's three joint axes and the
    elbow's), the same numbers, which are all the shoulder's angles need; prefix: as for
    _joint_frames (a finite difference in joint j keeps frames 0..j)."""
    frames, X = _joint_frames(np.asarray(q, dtype=float), count=3, prefix=prefix)
    return [*frames, X]


def _cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for 3-vectors, the same products as np.cross's, without its general-axes set-up
    (measured: 96 us a call, and the shoulder's angles made 3 calls of the planner's fits'
    thousands of evaluations); a (3, n): each column crossed with b (the fits' Jacobians)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def shoulder_angles_of(upper, fore) -> dict[str, float]:
    """shoulder_angles for the upper arm's and the forearm's directions in W (any lengths).
    Written out on the components, W's down (0, 0, -1), forward (0, 1, 0) and side (1, 0, 0)
    folded in: numpy's per-call overhead on 3-vectors made it 49 us a call, against 6 us
    written out (`python benchmarks/plan_benchmark.py` prints today's), and the planner's fits
    call it about 2,400 times a grid throw (tests check it against scipy's rotations)."""
    ux, uy, uz = (float(v) for v in upper)
    norm = math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / norm, uy / norm, uz / norm
    elevation = math.degrees(math.acos(min(max(-uz, -1.0), 1.0)))
    plane = math.degrees(math.atan2(uy, ux)) if elevation > 1e-6 else math.nan
    # The great-circle rotation taking the hanging arm to u carries the forward forearm to the
    # neutral one (Rodrigues' formula about down x u = (uy, -ux, 0)).
    s, c = math.hypot(uy, ux), -uz
    if s > 1e-12:
        kx, ky = uy / s, -ux / s
        nx, ny, nz = kx * ky * (1 - c), c + ky * ky * (1 - c), kx * s
    else:
        nx, ny, nz = 0.0, (1.0 if c > 0 else -1.0), 0.0
    fx, fy, fz = (float(v) for v in fore)
    along = ux * fx + uy * fy + uz * fz
    fx, fy, fz = fx - ux * along, fy - uy * along, fz - uz * along
    rotation = math.nan
    if math.sqrt(fx * fx + fy * fy + fz * fz) > 1e-9:
        along = ux * nx + uy * ny + uz * nz
        nx, ny, nz = nx - ux * along, ny - uy * along, nz - uz * along
        # About u, from neutral to the forearm; internal (towards -x at the hanging arm) is a
        # turn about +z there, i.e. about -u.
        sine = (ny * fz - nz * fy) * ux + (nz * fx - nx * fz) * uy + (nx * fy - ny * fx) * uz
        rotation = -math.degrees(math.atan2(sine, nx * fx + ny * fy + nz * fz))
    return {"elevation": elevation, "plane": plane, "rotation": rotation}


def shoulder_excess_deg(q: np.ndarray, frames=None) -> float:
    """How far (deg) the shoulder at q is outside SHOULDER_RANGES_DEG (0 within): see
    shoulder_excess_of. frames: joint_frames(q)[0], if the caller has them."""
    return shoulder_excess_of(shoulder_angles(q, frames))


def shoulder_excess_of(a: dict[str, float]) -> float:
    """How far (deg) shoulder angles `a` (shoulder_angles') are outside SHOULDER_RANGES_DEG:
    the upper arm's elevation past the limit of its plane (180 in front of and beside the body,
    falling linearly to the extension's 60 straight back, 60 behind the body; the table gives
    no limit across the body) and the rotation past its internal or external limit."""
    r = SHOULDER_RANGES_DEG
    excess = 0.0
    if not math.isnan(a["plane"]):
        plane = a["plane"]
        if plane >= 0.0:
            limit = r["flexion"] if plane >= 90.0 else r["abduction"]
        elif plane >= -90.0:
            limit = r["abduction"] + (r["abduction"] - r["extension"]) * plane / 90.0
        else:
            limit = r["extension"]
        excess = max(excess, a["elevation"] - limit)
    if not math.isnan(a["rotation"]):
        excess = max(
            excess, a["rotation"] - r["internal_rotation"], -a["rotation"] - r["external_rotation"]
        )
    return excess


def _human_limits() -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Joint limits (rad) from HUMAN_RANGES_DEG. With this DH table's offsets (tests check it
    against :func:`anatomical_angles`): q4 = flexion - pi, q5 = supination - pi / 2,
    q6 = pi / 2 - extension."""
    r = {k: tuple(math.radians(v) for v in values) for k, values in HUMAN_RANGES_DEG.items()}
    elbow = (r["elbow_flexion"][0] - math.pi, r["elbow_flexion"][1] - math.pi)
    forearm = tuple(v - math.pi / 2 for v in r["forearm_supination"])
    wrist = (math.pi / 2 - r["wrist_extension"][1], math.pi / 2 - r["wrist_extension"][0])
    # The shoulder's three DH angles are not the clinical shoulder angles (flexion, abduction,
    # rotation are a nonlinear function of all three); they keep the model's ranges.
    lower = (-0.5, 1.5, -3.7, elbow[0], forearm[0], wrist[0])
    upper = (2.9, 4.0, -0.9, elbow[1], forearm[1], wrist[1])
    return lower, upper


#: The human arm's limits (HUMAN_RANGES_DEG; the SDF's): the default.
HUMAN_JOINT_LIMITS = JointLimits(*_human_limits())
#: The first sessions' limits, wide enough for the thesis's catch poses, which fold the wrist back
#: 90-147 deg (no human wrist extends past about 70) and pronate the forearm up to 124 deg (a
#: human's 80): the thesis's scenario, which reproduces its grid.
WIDE_JOINT_LIMITS = JointLimits(
    lower=(-0.5, 1.5, -3.7, -3.0, -1.3, -1.3),
    upper=(2.9, 4.0, -0.9, -0.4, 1.8, 1.9),
)
JOINT_LIMIT_SETS: dict[str, JointLimits] = {"human": HUMAN_JOINT_LIMITS, "wide": WIDE_JOINT_LIMITS}
ARM_JOINT_LIMITS = HUMAN_JOINT_LIMITS


# ---------------------------------------------------------------------------------------------
# Inverse kinematics.


class IkStatus(enum.Enum):
    CONVERGED = "converged"
    MAX_ITERATIONS = "max_iterations"  # no convergence within the iteration budget
    DIVERGED = "diverged"  # the thesis's method ran away (joint step or angle too large)
    JOINT_LIMITS = "joint_limits"  # the nearest pose within the limits is not the target
    UNREACHABLE = "unreachable"  # the target is outside the workspace (stalled far from it)


@dataclasses.dataclass
class IkConfig:
    """Settings of :func:`solve_ik`."""

    method: str = "robust"  # "robust" (damped least squares, exact Jacobian) or "thesis"
    tolerance: float = 2.5e-4  # thesis: on every residual component, m and rad alike
    max_iterations: int = 50
    fd_step: float = 0.12  # rad; the thesis's forward-difference step ("thesis" only)
    damping: float = 1e-3  # damped-least-squares lambda ("robust"; m or rad)
    max_step: float = 0.3  # rad; largest joint change per iteration ("robust")
    respect_joint_limits: bool = True
    # "robust": iterations always taken, even when the seed is already within the tolerance.
    # One step more makes the solution nearly exact (quadratic convergence), so that q along a
    # path is smooth; stopping at the tolerance, as the thesis does, turns a slow stretch of the
    # path into a staircase of q_d whose steps show as torque noise (cf. section 6.3).
    min_iterations: int = 1

    def validate(self) -> None:
        if self.method not in IK_METHODS:
            raise ValueError(f"ik method {self.method!r} is not one of {sorted(IK_METHODS)}")
        for name, high in (("tolerance", 0.1), ("fd_step", 0.5), ("max_step", math.pi)):
            value = getattr(self, name)
            if not (math.isfinite(value) and 1e-12 <= value <= high):
                raise ValueError(f"ik {name} must be in [1e-12, {high:g}], got {value!r}")
        # Bounded: the IK runs at every control step, so a huge count is hours of solving.
        if not 1 <= self.max_iterations <= 1000:
            raise ValueError(f"ik max_iterations must be in [1, 1000], got {self.max_iterations}")
        if not 0 <= self.min_iterations <= self.max_iterations:
            raise ValueError(
                f"ik min_iterations must be in [0, max_iterations], got {self.min_iterations}"
            )
        # >= 1e-6: with none (or one whose square underflows), J J^T is singular wherever the
        # arm is singular (tests/test_hostile_inputs.py found it).
        if not (math.isfinite(self.damping) and 1e-6 <= self.damping <= 1.0):
            raise ValueError(f"ik damping must be in [1e-6, 1], got {self.damping!r}")


@dataclasses.dataclass
class IkResult:
    q: np.ndarray  # the solution, or the last iterate when not converged
    status: IkStatus
    iterations: int
    position_error: float  # m, |p(q) - p_desired|
    rotation_error: float  # rad, geodesic angle between R(q) and R_desired

    @property
    def success(self) -> bool:
        """True when the palm frame is at the target within the tolerance."""
        return self.status is IkStatus.CONVERGED


def pose_error(X: np.ndarray, X_desired: np.ndarray) -> tuple[float, float]:
    """(position error m, geodesic rotation angle rad) between two poses."""
    dp = float(np.linalg.norm(X[:3, 3] - X_desired[:3, 3]))
    return dp, rotation_angle(X_desired[:3, :3] @ X[:3, :3].T)


def rotation_angle(R: np.ndarray) -> float:
    """The angle (rad) of a rotation matrix (Drake's angle-axis: accurate near 0 and pi)."""
    return RotationMatrix(R).ToAngleAxis().angle()


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    """log(R) as a rotation vector (axis * angle)."""
    angle_axis = RotationMatrix(R).ToAngleAxis()
    return angle_axis.angle() * angle_axis.axis()


def _result(q, status, iterations, X_desired, X=None) -> IkResult:
    """The result at q; X is FK(q) when the caller has it already."""
    dp, dr = pose_error(forward_kinematics(q) if X is None else X, X_desired)
    return IkResult(np.asarray(q, dtype=float), status, iterations, dp, dr)


def _solve_thesis(X_desired, q0, config: IkConfig, limits: JointLimits) -> IkResult:
    x_d = pose_to_task(X_desired)
    q = np.array(q0, dtype=float)
    f = thesis_residual(q, x_d)
    for it in range(config.max_iterations + 1):
        if np.max(np.abs(f)) <= config.tolerance:
            status = IkStatus.CONVERGED
            if config.respect_joint_limits and not limits.contains(q, margin=1e-9):
                status = IkStatus.JOINT_LIMITS
            return _result(q, status, it, X_desired)
        if it == config.max_iterations:
            break
        J = np.empty((6, 6))
        for j in range(6):
            q_step = q.copy()
            q_step[j] += config.fd_step
            J[:, j] = (thesis_residual(q_step, x_d) - f) / config.fd_step
        try:
            dq = np.linalg.solve(J, f)
        except np.linalg.LinAlgError:
            return _result(q, IkStatus.DIVERGED, it, X_desired)
        q = q - dq
        if not np.all(np.isfinite(q)) or np.max(np.abs(q - q0)) > 4.0 * math.pi:
            return _result(q, IkStatus.DIVERGED, it + 1, X_desired)
        f = thesis_residual(q, x_d)
    return _result(q, IkStatus.MAX_ITERATIONS, config.max_iterations, X_desired)


def _dls_iterate(X_desired, q, config: IkConfig, limits: JointLimits, max_iterations: int):
    """Damped-least-squares iterations from q. Returns (q, FK(q), iterations, stalled)."""
    damping = config.damping**2 * np.eye(6)
    last_cost = math.inf
    stall = 0
    for it in range(max_iterations + 1):
        frames, X = _joint_frames(q)
        e = np.concatenate(
            [_rotation_vector(X_desired[:3, :3] @ X[:3, :3].T), X_desired[:3, 3] - X[:3, 3]]
        )
        converged = (
            max(float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))) <= config.tolerance
        )
        if (converged and it >= config.min_iterations) or it == max_iterations:
            return q, X, it, False
        cost = float(e @ e)
        stall = stall + 1 if cost > (1.0 - 1e-4) * last_cost else 0
        if stall >= 4:
            return q, X, it, True
        last_cost = min(cost, last_cost)
        J = _jacobian_from_frames(frames, X)
        free = np.ones(6, dtype=bool)
        for _ in range(2):
            # Joints pushed against a limit are held there; the free ones make up for them.
            Jf = J[:, free]
            dq = np.zeros(6)
            dq[free] = Jf.T @ np.linalg.solve(Jf @ Jf.T + damping, e)
            step = float(np.max(np.abs(dq)))
            if step > config.max_step:
                dq *= config.max_step / step
            if not config.respect_joint_limits:
                break
            q_new = q + dq
            blocked = ((q_new < limits.lower) | (q_new > limits.upper)) & free
            if not np.any(blocked):
                break
            free &= ~blocked
        q = q + dq
        if config.respect_joint_limits:
            q = limits.clip(q)
    raise AssertionError("unreachable: the loop returns at it == max_iterations")


def _solve_robust(
    X_desired, q0, config: IkConfig, limits: JointLimits, diagnose: bool = True
) -> IkResult:
    q = np.array(q0, dtype=float)
    if config.respect_joint_limits:
        q = limits.clip(q)
    q, X, it, stalled = _dls_iterate(X_desired, q, config, limits, config.max_iterations)
    result = _result(q, IkStatus.CONVERGED, it, X_desired, X)
    if max(result.position_error, result.rotation_error) <= config.tolerance:
        return result
    result.status = IkStatus.MAX_ITERATIONS
    if stalled:
        # Stuck: against the joint limits if the same target is reached without them, else
        # outside the workspace.
        result.status = IkStatus.UNREACHABLE
        if config.respect_joint_limits and diagnose:
            free = _solve_robust(
                X_desired, q, dataclasses.replace(config, respect_joint_limits=False), limits
            )
            if free.success:
                result.status = IkStatus.JOINT_LIMITS
    return result


IK_METHODS = {"thesis": _solve_thesis, "robust": _solve_robust}


def solve_ik(
    X_desired: np.ndarray,
    q_seed: np.ndarray,
    config: IkConfig = IkConfig(),
    limits: JointLimits = ARM_JOINT_LIMITS,
    diagnose: bool = True,
) -> IkResult:
    """Joint positions q (rad) that put the palm frame at X_desired (4x4, in T), from q_seed.

    Never raises for an unreachable target: the result's ``status`` says what happened.
    diagnose=False: a failed "robust" solve that stalled is reported UNREACHABLE without the
    second solve (without the joint limits) that tells JOINT_LIMITS from it; q and success
    are the same (the planner's scans, which read only those: a third of their solves)."""
    X_desired = np.asarray(X_desired, dtype=float)
    if config.method == "robust":
        return _solve_robust(X_desired, q_seed, config, limits, diagnose)
    return IK_METHODS[config.method](X_desired, q_seed, config, limits)


# ---------------------------------------------------------------------------------------------
# Frame helpers.


def X_W_T() -> np.ndarray:
    """Pose of the thesis frame T (arm_base) in the world W: same origin, rotated by R_W_T."""
    X = np.eye(4)
    X[:3, :3] = R_W_T
    return X


def to_world(X_T: np.ndarray) -> np.ndarray:
    return X_W_T() @ X_T
