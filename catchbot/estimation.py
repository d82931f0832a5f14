"""The ball's state from noisy position measurements (what a camera gives): a Kalman filter on
the ballistic model, and an extended one that knows air drag. Pure functions on numpy; the
filter is the project's own (a textbook one: Bar-Shalom, Li & Kirubarajan, Estimation with
Applications to Tracking and Navigation, 2001, ch. 5 and 10), since the point is its model.

State x = [p (3), v (3)] in W (m, m/s); covariance P (6 x 6). The process noise is white
acceleration of spectral density q (m^2/s^3) per axis: what neither model explains (spin,
gusts)."""

import dataclasses
import math

import numpy as np

from catchbot.ballistics import GRAVITY
from catchbot.drag import drag_flight, drag_plane_crossing

I3 = np.eye(3)
H = np.hstack([I3, np.zeros((3, 3))])  # a camera measures the position


@dataclasses.dataclass(frozen=True)
class BallEstimate:
    """The filter's belief at time t (s): mean x = [p, v] and covariance P."""

    t: float
    x: np.ndarray
    P: np.ndarray

    @property
    def p(self) -> np.ndarray:
        return self.x[:3]

    @property
    def v(self) -> np.ndarray:
        return self.x[3:]


@dataclasses.dataclass(frozen=True)
class FlightModel:
    """What the filter believes moves the ball: gravity and, if k > 0, quadratic drag
    a = g - k |v| v with k = rho Cd A / (2 m) (1/m; catchbot.drag.DragConfig.k)."""

    k: float = 0.0
    g: float = GRAVITY
    q: float = 1e-4  # m^2/s^3, white-acceleration noise per axis

    def acceleration(self, v: np.ndarray) -> np.ndarray:
        return np.array([0.0, 0.0, -self.g]) - self.k * float(np.linalg.norm(v)) * v

    def velocity_jacobian(self, v: np.ndarray) -> np.ndarray:
        """d a / d v."""
        speed = float(np.linalg.norm(v))
        if self.k == 0.0 or speed == 0.0:
            return np.zeros((3, 3))
        return -self.k * (speed * I3 + np.outer(v, v) / speed)


def initial_estimate(t: float, z, sigma_p: float, sigma_v: float = 10.0, v0=None) -> BallEstimate:
    """A belief from one measured position z (m): position to sigma_p, velocity v0 (zero by
    default) to sigma_v (m/s)."""
    x = np.concatenate(
        [np.asarray(z, dtype=float), np.zeros(3) if v0 is None else np.asarray(v0, dtype=float)]
    )
    return BallEstimate(t, x, np.diag([sigma_p**2] * 3 + [sigma_v**2] * 3))


def predict(est: BallEstimate, t: float, model: FlightModel, substep: float = 2e-3) -> BallEstimate:
    """The belief at t >= est.t: the mean through the model (RK4 substeps of at most
    `substep` s; exact for the ballistic model) and the covariance through its linearisation
    (the extended Kalman filter's; the Kalman filter's for k = 0)."""
    dt_total = t - est.t
    if dt_total < 0.0:
        raise ValueError(f"cannot predict backwards (from {est.t} s to {t} s)")
    n = max(1, math.ceil(dt_total / substep))
    dt = dt_total / n
    x, P = est.x.copy(), est.P.copy()

    def f(y):
        return np.concatenate([y[3:], model.acceleration(y[3:])])

    q = model.q
    Q = q * np.block([[dt**3 / 3 * I3, dt**2 / 2 * I3], [dt**2 / 2 * I3, dt * I3]])
    # The Jacobian's blocks set in place, and the constants made once: a filter predicts at
    # every measurement, and np.block at each substep was two thirds of a prediction's time.
    A = np.zeros((6, 6))
    A[:3, 3:] = I3
    identity, half_dt2 = np.eye(6), dt**2 / 2
    for _ in range(n):
        A[3:, 3:] = model.velocity_jacobian(x[3:])
        F = identity + A * dt + A @ A * half_dt2
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        P = F @ P @ F.T + Q
    return BallEstimate(t, x, 0.5 * (P + P.T))


def update(est: BallEstimate, z, sigma: float) -> BallEstimate:
    """The belief after a position measurement z (m) with noise sigma (m) per axis (Joseph
    form: the covariance stays symmetric and positive)."""
    R = sigma**2 * I3
    S = H @ est.P @ H.T + R
    K = np.linalg.solve(S, H @ est.P).T
    x = est.x + K @ (np.asarray(z, dtype=float) - H @ est.x)
    A = np.eye(6) - K @ H
    P = A @ est.P @ A.T + K @ R @ K.T
    return BallEstimate(est.t, x, 0.5 * (P + P.T))


def track(times, measurements, sigma: float, model: FlightModel) -> list[BallEstimate]:
    """Filter a sequence of (time, position) measurements: the belief after each. The first
    two measurements start it (position from the second, velocity from their difference, each
    with its uncertainty)."""
    times = np.asarray(times, dtype=float)
    zs = np.asarray(measurements, dtype=float)
    if len(times) < 2:
        raise ValueError("the filter needs at least two measurements to start")
    dt = times[1] - times[0]
    v0 = (zs[1] - zs[0]) / dt
    est = initial_estimate(times[1], zs[1], sigma, sigma_v=2.0 * sigma / dt + 1.0, v0=v0)
    out = [est]
    for t, z in zip(times[2:], zs[2:]):
        est = update(predict(est, t, model), z, sigma)
        out.append(est)
    return out


def rk4_step(y, h: float, k: float, g: float = GRAVITY) -> list[float]:
    """One RK4 step of h s of the state y = [p (3), v (3)] (a sequence of floats) under
    gravity g and quadratic drag k |v| v. On Python floats, not numpy: a filter predicts at
    every measurement, and the small-array overhead made its prediction 19 ms a call
    (cProfile), a third of a camera catch."""

    def f(y):
        vx, vy, vz = y[3], y[4], y[5]
        s = k * math.sqrt(vx * vx + vy * vy + vz * vz)
        return (vx, vy, vz, -s * vx, -s * vy, -g - s * vz)

    k1 = f(y)
    k2 = f([a + h / 2 * b for a, b in zip(y, k1)])
    k3 = f([a + h / 2 * b for a, b in zip(y, k2)])
    k4 = f([a + h * b for a, b in zip(y, k3)])
    return [a + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4) for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)]


def predicted_crossing(
    est: BallEstimate, model: FlightModel, plane_y: float, step: float = 1e-2, horizon: float = 3.0
) -> tuple[float, np.ndarray, np.ndarray]:
    """(time, position, velocity) where the believed mean path crosses the plane y_W = plane_y
    going towards -y (RK4 steps of `step` s, then the step that ends on the plane found by
    bisection on its length); ValueError if it does not within `horizon` s."""

    def rk4(x, h):
        return rk4_step(x, h, model.k, model.g)

    t, x = est.t, [float(a) for a in est.x]
    while t < est.t + horizon:
        nxt = rk4(x, step)
        if x[1] >= plane_y > nxt[1]:
            lo, hi = 0.0, step
            for _ in range(25):  # an RK4 step of the bisected length: the crossing to ~3e-10 s
                h = 0.5 * (lo + hi)
                y = rk4(x, h)
                lo, hi = (h, hi) if y[1] >= plane_y else (lo, h)
            y = np.array(rk4(x, 0.5 * (lo + hi)))
            return t + 0.5 * (lo + hi), y[:3], y[3:]
        t, x = t + step, nxt
    raise ValueError(f"the believed path does not cross y = {plane_y} m within {horizon} s")


def noisy_flight(
    p0,
    v0,
    mass: float,
    radius: float,
    drag,
    seed: int,
    sigma: float = 0.005,
    rate_hz: float = 100.0,
    lead_s: float = 0.3,
    plane_y: float = 0.35,
):
    """A recorded noisy flight, to test a filter on: the ball's drag flight (drag: a
    catchbot.drag.DragConfig) measured at rate_hz with Gaussian noise sigma (m, per axis; a
    generator seeded with `seed`) until lead_s before it crosses the plane y_W = plane_y.
    Returns (times, measurements, true positions, true velocities, crossing time, crossing
    point)."""

    t_cross, p_cross = drag_plane_crossing(p0, v0, mass, radius, drag, plane_y)
    times = np.arange(0.0, t_cross - lead_s, 1.0 / rate_hz)
    truth, v_truth = drag_flight(p0, v0, times, mass, radius, drag)
    rng = np.random.default_rng(seed)
    return times, truth + rng.normal(0.0, sigma, truth.shape), truth, v_truth, t_cross, p_cross


__all__ = [
    "BallEstimate",
    "FlightModel",
    "initial_estimate",
    "noisy_flight",
    "predict",
    "predicted_crossing",
    "rk4_step",
    "track",
    "update",
]
