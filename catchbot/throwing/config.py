"""The throw back's settings (ThrowConfig, a field of catchbot.scenario.Scenario) and the
times of its phases after the catch's hold."""

import dataclasses
import math

from catchbot.control_config import in_range

#: m; the farthest target a throw may be asked for, from the shoulder.
MAX_TARGET_DISTANCE_M = 10.0
#: The largest norm of ThrowConfig.release_residual (per m/s) and of its slope (per (m/s)^2).
MAX_RELEASE_RESIDUAL = 0.5
#: The release residual and its slope calibrated for each contact model (contact.model), the
#: fit printed by `catchbot throw-study --distances 2 2.5 3 3.5 4 --heights -0.45 -0.2 0 0.2
#: --set "{throw: {release_residual: [], release_residual_slope: []}}"` with
#: `--contact MODEL` (20 practice throws, none of them the grid's, at the least-speed
#: elevation; one left out of each fit as off its line; docs/throw.md, "The release's
#: residual"). ThrowConfig's defaults (None) take the scenario's model's.
CALIBRATED_RESIDUALS = {
    "point": ((0.0273, -0.0387, 0.1225), (-0.0198, 0.0053, -0.0078)),
    "hydroelastic": ((0.0315, -0.0277, 0.1798), (-0.0173, 0.0035, -0.0170)),
}
#: What the palm's normal at the release may be along (ThrowConfig.palm_normal).
PALM_NORMALS = ("load", "velocity")
#: How the release's elevation is chosen (ThrowConfig.elevation_rule).
ELEVATION_RULES = ("fixed", "least_speed")


@dataclasses.dataclass
class ThrowConfig:
    """Throw the caught ball back (thesis section 7.2) instead of dropping it in the bin. Off by
    default: the catch and drop are the thesis's."""

    enabled: bool = False
    # m, in W: where the ball should come down; empty: the point the throw was launched from
    # (the thrower's hand), at its height.
    target_m: list[float] = dataclasses.field(default_factory=list)
    # m: a throw whose ball crosses the target's height within this of the target is `thrown`.
    tolerance_m: float = 0.15
    # deg above the horizontal of the release velocity (45: the least speed for a target at
    # the release's height in a vacuum), with elevation_rule "fixed".
    elevation_deg: float = 45.0
    # "fixed": elevation_deg for every target; "least_speed": per target, the elevation that
    # needs the least release speed in a vacuum, 45 deg + half the target's angle above the
    # release point (release.least_speed_elevation_deg), so that near and high targets can
    # be thrown to at all (at 45 deg the ball passes them on its way up) and far ones need
    # less speed; the landing is then first-order insensitive to the elevation's error.
    elevation_rule: str = "least_speed"
    # s from the end of the catch's hold to the wind-up pose (a rest-to-rest cubic).
    windup_s: float = 0.5
    # s of the swing: every joint accelerates at a constant rate from the wind-up to the
    # release state (the palm's stroke is the release speed x swing_s / 2).
    swing_s: float = 0.15
    # s of the follow-through: every joint brakes at a constant rate to rest after the release.
    follow_through_s: float = 0.1
    # What the palm's normal is along at the release: "load", the ball's load (the palm's
    # acceleration less gravity: the ball lies on the palm with no force across it, so it does
    # not roll while the digits open), or "velocity", the release velocity (the ball pushed
    # straight; on this arm's curved swing it rolls across the palm: docs/throw.md).
    palm_normal: str = "load"
    # s before the release at which the digits start to open; they are open at the release
    # (the ball, pressed into the palm by the swing's acceleration, stays on it meanwhile).
    open_lead_s: float = 0.05
    # rad/s: no joint may be asked to move faster (a human arm's joints reach 10-50 rad/s in
    # a throw; this arm's motors are sized for the catch).
    max_joint_speed_rad_s: float = 15.0
    # The release's residual: the ball's velocity as it leaves the hand less the palm's, in
    # the palm's frame at the release, per m/s of the palm's speed (the ball rolls on the palm
    # as the digits open, and the palm overshoots once unloaded: docs/throw.md), as
    # release_residual + release_residual_slope x the planned release speed (m/s). The planner
    # asks the palm for the velocity that, with it, gives the ball the planned one. Calibrated
    # from practice throws: `catchbot throw-study` fits it (docs/throw.md names the command).
    # None (the default): the calibration of the scenario's contact model
    # (CALIBRATED_RESIDUALS, release_residual_for); both empty: none (the palm's velocity is
    # the ball's).
    release_residual: list[float] | None = None
    release_residual_slope: list[float] | None = None  # per m/s
    # s after the release the run may go on for the ball to come down through the target's
    # height (it ends earlier once the ball lies on the floor).
    flight_allowance_s: float = 2.5

    def validate(self) -> None:
        """ValueError naming the field, its value and the allowed range."""
        if self.target_m and (
            len(self.target_m) != 3
            or not all(math.isfinite(v) for v in self.target_m)
            or math.hypot(*self.target_m) > MAX_TARGET_DISTANCE_M
        ):
            raise ValueError(
                f"throw.target_m must be empty (the launch point) or 3 finite numbers (m, in W) "
                f"within {MAX_TARGET_DISTANCE_M:g} m of the shoulder, got {self.target_m}"
            )
        for name, low, high in (
            ("tolerance_m", 0.001, 2.0),
            ("elevation_deg", 5.0, 85.0),
            ("windup_s", 0.1, 3.0),
            ("swing_s", 0.05, 1.0),
            ("follow_through_s", 0.02, 1.0),
            ("open_lead_s", 0.0, 0.2),
            ("max_joint_speed_rad_s", 1.0, 50.0),
            ("flight_allowance_s", 0.5, 10.0),
        ):
            in_range(f"throw.{name}", getattr(self, name), low, high)
        for name in ("release_residual", "release_residual_slope"):
            value = getattr(self, name)
            if value and (  # (None: the calibration; []: none)
                len(value) != 3
                or not all(math.isfinite(v) for v in value)
                or math.hypot(*value) > MAX_RELEASE_RESIDUAL
            ):
                raise ValueError(
                    f"throw.{name} must be empty (none) or 3 finite numbers (the palm's frame) "
                    f"of norm at most {MAX_RELEASE_RESIDUAL:g}, got {value}"
                )
        if self.elevation_rule not in ELEVATION_RULES:
            raise ValueError(
                f"throw.elevation_rule must be one of {', '.join(ELEVATION_RULES)}, got "
                f"{self.elevation_rule!r}"
            )
        if self.palm_normal not in PALM_NORMALS:
            raise ValueError(
                f"throw.palm_normal must be one of {', '.join(PALM_NORMALS)}, got "
                f"{self.palm_normal!r}"
            )
        if self.open_lead_s >= self.swing_s:
            raise ValueError(
                f"throw.open_lead_s ({self.open_lead_s:g} s) must be shorter than the swing "
                f"(throw.swing_s, {self.swing_s:g} s): the digits open during it"
            )


@dataclasses.dataclass(frozen=True)
class ThrowPhases:
    """When each phase of the throw starts (s, simulation time): the wind-up (the catch's hold
    ends), the swing (at the wind-up pose), the release (the release state; the digits are
    open), the follow-through's end (the arm at rest)."""

    windup: float
    swing: float
    release: float
    end: float


def release_residual_for(config: ThrowConfig, contact_model: str) -> tuple[list, list]:
    """(release_residual, release_residual_slope) the planner uses: the config's, or where it
    leaves one None, the calibration for contact_model (CALIBRATED_RESIDUALS); [] is none."""
    calibrated = CALIBRATED_RESIDUALS.get(contact_model)
    out = []
    for k, value in enumerate((config.release_residual, config.release_residual_slope)):
        if value is None:
            if calibrated is None:
                raise ValueError(
                    f"no release residual is calibrated for contact model {contact_model!r}; "
                    f"calibrated: {', '.join(CALIBRATED_RESIDUALS)} (set throw.release_residual)"
                )
            value = calibrated[k]
        out.append([float(v) for v in value])
    return out[0], out[1]


def throw_phases(hold_end: float, config: ThrowConfig) -> ThrowPhases:
    """The throw's phase times after a catch whose hold ends at hold_end (s)."""
    swing = hold_end + config.windup_s
    release = swing + config.swing_s
    return ThrowPhases(hold_end, swing, release, release + config.follow_through_s)


__all__ = [
    "CALIBRATED_RESIDUALS",
    "MAX_TARGET_DISTANCE_M",
    "ThrowConfig",
    "ThrowPhases",
    "release_residual_for",
    "throw_phases",
]
