"""Ball flight: the ballistic path (g, no drag, as in the thesis) and its crossing of the catch
plane. Pure numpy, world frame W (z up, origin at the shoulder), SI units."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

GRAVITY = 9.81  # m/s^2, the thesis's value
CATCH_PLANE_Y = 0.35  # m, the catch plane y_W = 0.35 (0.35 m in front of the shoulder)
FLOOR_Z = -1.2  # m, the floor of the room in W

# What a throw may be, so that no throw asks for hours of simulation: a fast baseball pitch is
# about 45 m/s, but nothing faster than a hard throw between people (~30 m/s) is catchable here.
MAX_SPEED = 30.0  # m/s
MAX_DISTANCE = 20.0  # m, of the ball's start from the shoulder
MAX_FLIGHT_TIME = 5.0  # s, to the catch plane


class BallFlightError(ValueError):
    """The ball never reaches the catch plane (moves away from it, or lands first)."""


@dataclasses.dataclass(frozen=True)
class PlaneCrossing:
    """Where and when the ball's centre crosses the catch plane."""

    time: float  # s, from the moment the state was measured
    p_WBall: np.ndarray  # m, the crossing point in W
    v_WBall: np.ndarray  # m/s, the ball's velocity there


def check_state(p_WBall, v_WBall) -> tuple[np.ndarray, np.ndarray]:
    """The position (m) and velocity (m/s) as float arrays of 3; ValueError if not finite."""
    p = np.asarray(p_WBall, dtype=float).reshape(-1)
    v = np.asarray(v_WBall, dtype=float).reshape(-1)
    if p.shape != (3,) or v.shape != (3,):
        raise BallFlightError("the ball's position and velocity must have 3 components each")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
        raise BallFlightError(f"the ball's state must be finite numbers, got p={p}, v={v}")
    with np.errstate(over="ignore"):  # a huge value is refused below, without a warning
        distance, speed = float(np.linalg.norm(p)), float(np.linalg.norm(v))
    if distance > MAX_DISTANCE:
        raise BallFlightError(
            f"the ball starts {distance:.3g} m from the shoulder; "
            f"at most {MAX_DISTANCE:g} m is allowed"
        )
    if speed > MAX_SPEED:
        raise BallFlightError(
            f"the ball's speed is {speed:.3g} m/s; at most {MAX_SPEED:g} m/s is allowed"
        )
    return p, v


def ballistic_state(p0, v0, t: float, g: float = GRAVITY) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity t seconds after (p0, v0) under gravity g along -z_W."""
    p0, v0 = np.asarray(p0, dtype=float), np.asarray(v0, dtype=float)
    a = np.array([0.0, 0.0, -g])
    return p0 + v0 * t + 0.5 * a * t * t, v0 + a * t


def landing_time(p0, v0, floor_z: float = FLOOR_Z, g: float = GRAVITY) -> float:
    """Time (s) at which the ball's centre falls to height floor_z."""
    # floor_z = z0 + vz t - g t^2 / 2, the later root.
    z0, vz = float(p0[2]), float(v0[2])
    disc = vz * vz + 2.0 * g * (z0 - floor_z)
    if disc < 0.0:
        return 0.0
    return (vz + math.sqrt(disc)) / g


def plane_crossing(
    p_WBall, v_WBall, plane_y: float = CATCH_PLANE_Y, g: float = GRAVITY, floor_z: float = FLOOR_Z
) -> PlaneCrossing:
    """The crossing of the plane y_W = plane_y by a ball at p_WBall moving at v_WBall.

    The ball must move towards the plane (it flies towards -y) and reach it before its centre
    falls to floor_z; otherwise BallFlightError says which."""
    p, v = check_state(p_WBall, v_WBall)
    gap = p[1] - plane_y
    if gap <= 0.0:
        raise BallFlightError(
            f"the ball (y = {p[1]:.3f} m) is not in front of the catch plane y = {plane_y} m"
        )
    if v[1] >= 0.0:
        raise BallFlightError(
            f"the ball moves away from the catch plane (v_y = {v[1]:.3f} m/s; it must be < 0)"
        )
    t = gap / -v[1]
    t_land = landing_time(p, v, floor_z, g)
    if t > t_land:
        raise BallFlightError(
            f"the ball lands (z = {floor_z} m at t = {t_land:.3f} s) before it reaches the "
            f"catch plane (t = {t:.3f} s)"
        )
    if t > MAX_FLIGHT_TIME:
        raise BallFlightError(
            f"the ball takes {t:.3g} s to reach the catch plane; at most "
            f"{MAX_FLIGHT_TIME:g} s is allowed"
        )
    p_c, v_c = ballistic_state(p, v, t, g)
    p_c[1] = plane_y  # exact, not rounded
    return PlaneCrossing(time=t, p_WBall=p_c, v_WBall=v_c)


def thesis_throw(
    x: float,
    h: float,
    speed: float = 5.2,
    elevation_deg: float = 45.0,
    plane_y: float = CATCH_PLANE_Y,
    g: float = GRAVITY,
) -> tuple[np.ndarray, np.ndarray]:
    """The thesis's throw (section 6.1): a ball thrown towards -y_W at `speed` (m/s) and
    `elevation_deg` that crosses the catch plane at (x, plane_y, h), at the height it was thrown
    from. Returns its initial position and velocity in W."""
    if not (math.isfinite(speed) and 0.0 < speed <= MAX_SPEED):
        raise BallFlightError(f"the throw speed must be in (0, {MAX_SPEED:g}] m/s, got {speed:g}")
    if not (math.isfinite(elevation_deg) and 0.0 < elevation_deg < 90.0):
        raise BallFlightError(
            f"the throw elevation must be between 0 and 90 deg (exclusive), got {elevation_deg}"
        )
    if not (math.isfinite(x) and math.isfinite(h)):
        raise BallFlightError(f"the target must be finite numbers, got ({x}, {h})")
    if max(abs(x), abs(h)) > MAX_DISTANCE:
        raise BallFlightError(
            f"the target ({x:g}, {h:g}) m is more than {MAX_DISTANCE:g} m from the shoulder"
        )
    e = math.radians(elevation_deg)
    flight_range = speed * speed * math.sin(2.0 * e) / g  # back at the same height
    p0 = np.array([x, plane_y + flight_range, h])
    if not p0[1] > plane_y:  # a speed so small that the throw's range rounds to nothing
        raise BallFlightError(
            f"the throw speed {speed:g} m/s is too small: at {elevation_deg:g} deg the ball "
            f"would be thrown from the catch plane itself ({flight_range:.3g} m in front of it)"
        )
    v0 = np.array([0.0, -speed * math.cos(e), speed * math.sin(e)])
    return p0, v0
