"""The waist: the trunk's axial rotation, a yaw of the body and the arm on it about the body's
vertical midline, which turns the shoulder so that the palm can face a ball it could not face
within the shoulder's human ranges (docs/body.md measures the bound: of the body map's 38
facing and digits losses, 5 faced within 10 deg anywhere on their paths, 33 once the body
turns up to 40 deg).

The planner plans the arm as always, in the frame of the turned trunk: it sees the ball's path
turned by -yaw about the waist's axis (PredictedCatch.turned), and the trunk turns to the yaw
on a cubic that ends before the catch and turns back to 0 from the end of the hold to the drop,
so that the drop pose is the bin's (waist_motion). Pure math on numpy and Drake's
PiecewisePolynomial; no systems."""

import dataclasses
import math

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from catchbot.control_config import in_range


@dataclasses.dataclass
class WaistConfig:
    """The waist joint (a scenario's ``waist``; only with the body: Scenario.has_waist).
    limit_deg 0: none, the body welded as before. A turn is tried only where the plan without
    one faces the ball worse than min_shortfall_deg, and kept where it faces it at least
    min_gain_deg better."""

    # deg, the turn's range either way (0: no waist joint). A person's thoracolumbar axial
    # rotation is about 45 deg (the AAOS's normal range); 40 keeps within it.
    limit_deg: float = 40.0
    # The turns tried, in this order, as fractions of the range: across the body first (+yaw
    # turns the right shoulder forward, towards -x). The quarter turns are the ones a fast
    # throw leaves time for (docs/body.md, "The waist").
    turn_fractions: list[float] = dataclasses.field(
        default_factory=lambda: [1.0, 0.5, 0.25, -0.25, -0.5, -1.0]
    )
    min_shortfall_deg: float = 20.0
    min_gain_deg: float = 10.0
    # deg/s, the trunk's fastest turn (a cubic's peak speed is 1.5 x its mean): a person turns
    # the trunk at several hundred deg/s in a throw; a catch asks less.
    max_speed_deg_s: float = 300.0
    # s, the turn ends this long before the catch, for the PD to settle (its stiffness settles
    # it in about that: sqrt(kp / I) ~ 120 rad/s).
    settle_s: float = 0.03
    # N m/rad, N m s/rad: the waist's PD, stiff enough that the arm's reactions turn the trunk
    # under 0.2 deg (3000 / 150 let them turn it 0.6 deg, 5 mm at the hand: docs/body.md).
    kp: float = 20000.0
    kd: float = 400.0
    # N m: the turn's torque (a chosen value of the order of a man's axial trunk strength, not
    # sourced here); the planned turn asks at most TORQUE_SHARE of it.
    effort_limit: float = 100.0

    @property
    def enabled(self) -> bool:
        return self.limit_deg > 0.0

    def validate(self) -> None:
        in_range("waist.limit_deg", self.limit_deg, 0.0, 60.0)
        for k, f in enumerate(self.turn_fractions):
            in_range(f"waist.turn_fractions[{k}]", f, -1.0, 1.0)
        in_range("waist.min_shortfall_deg", self.min_shortfall_deg, 0.0, 180.0)
        in_range("waist.min_gain_deg", self.min_gain_deg, 0.0, 180.0)
        in_range("waist.max_speed_deg_s", self.max_speed_deg_s, 0.0, 2000.0, low_open=True)
        in_range("waist.settle_s", self.settle_s, 0.0, 1.0)
        in_range("waist.kp", self.kp, 0.0, 1e6, low_open=True)
        in_range("waist.kd", self.kd, 0.0, 1e5)
        in_range("waist.effort_limit", self.effort_limit, 0.0, 1e4, low_open=True)

    def turns_rad(self) -> list[float]:
        """The turns tried (rad), in order."""
        return [math.radians(f * self.limit_deg) for f in self.turn_fractions if f != 0.0]


@dataclasses.dataclass(frozen=True)
class WaistTurn:
    """A plan's turn of the waist: started at t0 (s), to yaw (rad), reached at turned_by (s)."""

    t0: float
    yaw: float
    turned_by: float

    def motion(self, hold_end: float, at_drop: float) -> PiecewisePolynomial:
        """The yaw over time for a catch whose hold ends at hold_end and whose drop pose is
        reached at at_drop (s): waist_motion."""
        return waist_motion(self.t0, self.yaw, self.turned_by, hold_end, at_drop)


def waist_motion(
    t0: float, yaw: float, turned_by: float, hold_end: float, at_drop: float
) -> PiecewisePolynomial:
    """The waist's yaw (rad) over time: at rest at 0 from t0, turned to yaw by turned_by (s) on
    a cubic from rest to rest, held to hold_end, back to 0 by at_drop (the drop pose is the
    unturned arm's)."""
    breaks = [t0, turned_by, hold_end, at_drop]
    samples = np.array([[0.0, yaw, yaw, 0.0]])
    return PiecewisePolynomial.CubicHermite(breaks, samples, np.zeros((1, 4)))


def yaw_at(motion: PiecewisePolynomial, t: float) -> np.ndarray:
    """[yaw (rad), its rate (rad/s), its acceleration (rad/s^2)] along the motion at t (s),
    still (rate and acceleration 0) outside its times: the trunk at rest before and after."""
    if not motion.start_time() < t < motion.end_time():
        t = min(max(t, motion.start_time()), motion.end_time())
        return np.array([motion.value(t)[0, 0], 0.0, 0.0])
    return np.array([motion.value(t)[0, 0], *(motion.EvalDerivative(t, k)[0, 0] for k in (1, 2))])


#: The share of the waist's effort limit its planned turn may ask at its peak (the rest for the
#: PD's corrections and the arm's reactions).
TORQUE_SHARE = 0.8


@dataclasses.dataclass(frozen=True)
class WaistDrive:
    """What the trajectory source needs of a scenario's waist: its config, its axis (x_W m,
    catchbot.arm_model.waist_axis_x), and how its PD is fed. The command for the yaw q(t) is
    [q + (I q'' + f Kd q') / Kp, (1 - f) q']: the torque I q'' the turn needs (I kg m^2, the
    waist's own entry of the plant's mass matrix at the start pose) folded into the position,
    as the arm's feedforward is on a continuous plant, and there (f = 1) the desired velocity
    folded too (Drake 1.51.1's CENIC applies it with the wrong sign: docs/drake_reports.md)."""

    config: WaistConfig
    axis_x: float
    inertia: float
    fold_velocity: bool

    def turn_time(self, yaw: float) -> float:
        """s: the shortest cubic from rest to rest that turns by yaw (rad) within the config's
        max_speed_deg_s (a cubic's peak speed is 1.5 x its mean) and with its peak torque
        (6 |yaw| I / T^2) within TORQUE_SHARE of the effort limit."""
        speed = 1.5 * abs(yaw) / math.radians(self.config.max_speed_deg_s)
        torque = math.sqrt(
            6.0 * abs(yaw) * self.inertia / (TORQUE_SHARE * self.config.effort_limit)
        )
        return max(speed, torque)

    def turn(self, t0: float, yaw: float, t_catch: float) -> "WaistTurn | None":
        """The turn by yaw (rad) from t0 (s) for a catch at t_catch: over all the time there is
        up to settle_s before the catch (the gentlest cubic: the arm on the trunk is swung
        least), None where even the fastest would end later."""
        turned_by = t_catch - self.config.settle_s
        if turned_by < t0 + self.turn_time(yaw):
            return None
        return WaistTurn(t0, yaw, turned_by)

    def desired_state(self, motion: PiecewisePolynomial, t: float) -> np.ndarray:
        """[q_d, v_d] for the plant's PD at time t (s) along the yaw's motion."""
        q, v, a = yaw_at(motion, t)
        c = self.config
        f = 1.0 if self.fold_velocity else 0.0
        return np.array([q + (self.inertia * a + f * c.kd * v) / c.kp, (1.0 - f) * v])
