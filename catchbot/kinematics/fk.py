"""The thesis's arm kinematics (section 5.1, Table 5.1, Appendix A): the Denavit-Hartenberg
table, forward kinematics, the geometric Jacobian and the ZXZ Euler angles of the task
components. numpy only; no Drake systems.

Everything is in the thesis frame T (the DH base, y up), which the SDF model exposes as the frame
``arm_base``. Joint positions q are the DH variables q1..q6 of Table 5.1, identical to Drake's
joint positions of ``sdf/catchbot_arm.sdf`` (tests/test_model.py checks FK against Drake's)."""

import dataclasses
import math

import numpy as np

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


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for 3-vectors, the same products as np.cross's, without its general-axes set-up
    (measured: 96 us a call, and the shoulder's angles made 3 calls of the planner's fits'
    thousands of evaluations); a (3, n): each column crossed with b (the fits' Jacobians)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


# ---------------------------------------------------------------------------------------------
# Frame helpers.


def X_W_T() -> np.ndarray:
    """Pose of the thesis frame T (arm_base) in the world W: same origin, rotated by R_W_T."""
    X = np.eye(4)
    X[:3, :3] = R_W_T
    return X


def to_world(X_T: np.ndarray) -> np.ndarray:
    return X_W_T() @ X_T
