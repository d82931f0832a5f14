"""The release state of a throw: where and how fast the ball must leave the hand to come down
through a target point. Pure math (numpy, scipy), world frame W (z up), SI units.

The flight is gravity and, with air, the quadratic drag law a = g - k |v| v (k = rho Cd A /
(2 m), catchbot.drag.DragConfig.k), integrated by scipy's solve_ivp with an event at the
target's height; the release velocity at a given elevation is the root (scipy's least_squares)
of the landing point's horizontal miss, started from the vacuum's closed-form answer."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

from catchbot.ballistics import GRAVITY

#: s: no throw's flight is planned longer than this.
MAX_FLIGHT_S = 5.0
#: s: the flight's integration steps are at most this long (the event's resolution).
MAX_EVENT_STEP_S = 0.01
#: m: the planned landing is within this of the target (the root's tolerance).
LANDING_TOLERANCE_M = 1e-6


class ReleaseError(ValueError):
    """No release at the asked elevation brings the ball down through the target."""


@dataclasses.dataclass(frozen=True)
class ReleasePlan:
    """The ball's state as it leaves the hand, and the flight it gives (m, m/s, s, in W)."""

    p_WRelease: np.ndarray
    v_WRelease: np.ndarray
    flight_time_s: float  # from the release to the target's height, coming down
    p_WLanding: np.ndarray  # where the planned flight crosses the target's height
    k: float  # 1/m, the drag the flight was planned with (0: a vacuum)

    @property
    def speed(self) -> float:
        return float(np.linalg.norm(self.v_WRelease))

    @property
    def direction(self) -> np.ndarray:
        return self.v_WRelease / self.speed


def vacuum_speed(p_release, p_target, elevation_deg: float, g: float = GRAVITY) -> float:
    """m/s: the release speed at elevation_deg that brings a ball from p_release down through
    p_target in a vacuum (closed form: R tan e - g R^2 / (2 s^2 cos^2 e) = dz). ReleaseError
    when no speed does: the target is above the elevation's line (R tan e <= dz), or the one
    speed that reaches it does so on the way up (the apex beyond it)."""
    p0, p1 = np.asarray(p_release, dtype=float), np.asarray(p_target, dtype=float)
    R = float(np.hypot(*(p1[:2] - p0[:2])))
    dz = float(p1[2] - p0[2])
    e = math.radians(elevation_deg)
    rise = R * math.tan(e) - dz
    if not (R > 0.0 and rise > 0.0):
        raise ReleaseError(
            f"a ball released at {elevation_deg:g} deg cannot come down through a target "
            f"{R:.3g} m away and {dz:+.3g} m up: raise the elevation (above "
            f"{math.degrees(math.atan2(dz, R)) if R > 0 else 90:.3g} deg)"
        )
    speed = math.sqrt(g * R * R / (2.0 * math.cos(e) ** 2 * rise))
    if R < speed * speed * math.sin(e) * math.cos(e) / g:  # the apex is beyond the target
        raise ReleaseError(
            f"a ball released at {elevation_deg:g} deg passes a target {R:.3g} m away and "
            f"{dz:+.3g} m up on its way up, not coming down: raise the elevation"
        )
    return speed


#: deg: the least-speed elevation is kept this far inside (0, 90) (plan_release's range).
ELEVATION_MARGIN_DEG = 5.0


def least_speed_elevation_deg(p_release, p_target) -> float:
    """deg: the elevation that brings a ball from p_release down through p_target (m, W) with
    the least speed in a vacuum, 45 deg + half the target's angle above the horizontal from
    p_release (the closed form; with drag the least speed is at a slightly lower elevation,
    and the speed's minimum is flat: docs/throw.md), kept ELEVATION_MARGIN_DEG inside (0, 90).
    At that elevation the landing point does not move, to first order, with the elevation."""
    p0, p1 = np.asarray(p_release, dtype=float), np.asarray(p_target, dtype=float)
    angle = math.degrees(math.atan2(float(p1[2] - p0[2]), float(np.hypot(*(p1[:2] - p0[:2])))))
    return float(np.clip(45.0 + angle / 2.0, ELEVATION_MARGIN_DEG, 90.0 - ELEVATION_MARGIN_DEG))


def flight_to_height(p0, v0, z: float, k: float = 0.0, g: float = GRAVITY):
    """(t, p, v): the flight from (p0, v0) first crossing the height z coming down (gravity and
    drag k, solve_ivp at tolerances 1e-11), or None when it does not within MAX_FLIGHT_S."""

    gravity = np.array([0.0, 0.0, -g])

    def rhs(_, y):
        v = y[3:]
        return np.concatenate([v, gravity - k * math.sqrt(float(v @ v)) * v])

    def down_through(_, y):
        return y[2] - z

    down_through.terminal, down_through.direction = True, -1.0
    y0 = np.concatenate([np.asarray(p0, dtype=float), np.asarray(v0, dtype=float)])
    # (max_step: the solver's steps are long on a near-parabola, and one that spans both the
    # rise and the fall through z would miss the event, as a target just under the apex did.)
    sol = solve_ivp(
        rhs,
        (0.0, MAX_FLIGHT_S),
        y0,
        events=down_through,
        rtol=1e-11,
        atol=1e-11,
        method="DOP853",
        max_step=MAX_EVENT_STEP_S,
    )
    if not len(sol.t_events[0]):
        return None
    y = sol.y_events[0][0]
    return float(sol.t_events[0][0]), y[:3], y[3:]


def _velocity(speed: float, azimuth: float, elevation: float) -> np.ndarray:
    c = math.cos(elevation)
    return speed * np.array([c * math.cos(azimuth), c * math.sin(azimuth), math.sin(elevation)])


def plan_release(
    p_release, p_target, elevation_deg: float, k: float = 0.0, g: float = GRAVITY
) -> ReleasePlan:
    """The release velocity at elevation_deg above the horizontal that brings a ball released
    at p_release (m, W) down through p_target (m, W) under gravity g and drag k (1/m; 0 in a
    vacuum): its speed and azimuth are the root of the landing's horizontal miss at the
    target's height (scipy least_squares on solve_ivp flights, from the vacuum's closed form).
    ReleaseError when there is none (the target above the elevation's line; drag too strong)."""
    p0, p1 = np.asarray(p_release, dtype=float), np.asarray(p_target, dtype=float)
    if not (np.all(np.isfinite(p0)) and np.all(np.isfinite(p1))):
        raise ReleaseError(f"the release point and the target must be finite, got {p0}, {p1}")
    if not 0.0 < elevation_deg < 90.0:
        raise ReleaseError(f"the elevation must be in (0, 90) deg, got {elevation_deg:g}")
    e = math.radians(elevation_deg)
    azimuth0 = math.atan2(p1[1] - p0[1], p1[0] - p0[0])
    speed0 = vacuum_speed(p0, p1, elevation_deg, g)

    def miss(x):
        flight = flight_to_height(p0, _velocity(x[0], x[1], e), p1[2], k, g)
        if flight is None:
            return np.array([1e3, 1e3])
        return flight[1][:2] - p1[:2]

    fit = least_squares(
        miss,
        [speed0, azimuth0],
        bounds=([0.1 * speed0, azimuth0 - 1.0], [10.0 * speed0, azimuth0 + 1.0]),
        xtol=1e-14,
        ftol=1e-14,
        gtol=1e-14,
    )
    v = _velocity(fit.x[0], fit.x[1], e)
    flight = flight_to_height(p0, v, p1[2], k, g)
    if flight is None or np.linalg.norm(flight[1][:2] - p1[:2]) > LANDING_TOLERANCE_M:
        raise ReleaseError(
            f"no release at {elevation_deg:g} deg from {np.round(p0, 3).tolist()} lands on "
            f"{np.round(p1, 3).tolist()} (drag k = {k:.3g} 1/m)"
        )
    return ReleasePlan(p0, v, flight[0], flight[1], k)


__all__ = [
    "ReleaseError",
    "ReleasePlan",
    "flight_to_height",
    "least_speed_elevation_deg",
    "plan_release",
    "vacuum_speed",
]
