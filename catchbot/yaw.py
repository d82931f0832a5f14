"""Turns about a vertical axis (z_W): the waist's yaw of the trunk, and what the turned trunk
sees of the world (catchbot.planning.waist). numpy, and Drake's RotationMatrix."""

import numpy as np
from pydrake.math import RotationMatrix


def rotation_z(yaw: float) -> np.ndarray:
    """R (3, 3) of a turn by yaw (rad) about z (Drake's RotationMatrix.MakeZRotation)."""
    return RotationMatrix.MakeZRotation(yaw).matrix()


def turn_points(p: np.ndarray, yaw: float, axis_x: float) -> np.ndarray:
    """Points p (..., 3) m in W turned by yaw (rad) about the vertical axis through
    (axis_x, 0). yaw 0 returns p unchanged (the same floats)."""
    p = np.asarray(p, dtype=float)
    if yaw == 0.0:
        return p
    c = np.array([axis_x, 0.0, 0.0])
    return (p - c) @ rotation_z(yaw).T + c


def turn_vectors(v: np.ndarray, yaw: float) -> np.ndarray:
    """Vectors v (..., 3) turned by yaw (rad) about z."""
    v = np.asarray(v, dtype=float)
    return v if yaw == 0.0 else v @ rotation_z(yaw).T


def turn_points_by(p: np.ndarray, yaws: np.ndarray, axis_x: float) -> np.ndarray:
    """Points p (N, 3) each turned by its own yaw (N,) rad about the waist's axis."""
    p = np.asarray(p, dtype=float)
    yaws = np.asarray(yaws, dtype=float)
    if not np.any(yaws):
        return p
    c, s = np.cos(yaws), np.sin(yaws)
    d = p - [axis_x, 0.0, 0.0]
    out = np.empty_like(p)
    out[:, 0] = c * d[:, 0] - s * d[:, 1] + axis_x
    out[:, 1] = s * d[:, 0] + c * d[:, 1]
    out[:, 2] = p[:, 2]
    return out
