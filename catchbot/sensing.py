"""How the catch sees the ball: exactly, once at the throw (the thesis's), or as a camera would
(positions at a rate, late, noisy, some lost; seeded), filtered by catchbot.estimation."""

import dataclasses
import math

SENSING_MODES = ("exact", "camera")


@dataclasses.dataclass
class SensingConfig:
    """The ball's sensing. "exact": the thesis's single exact measurement of position and
    velocity at the throw. "camera": positions only, sampled at rate_hz, each with Gaussian
    noise of noise_m per axis, delivered latency_s after it was taken, a fraction dropout of
    them lost (drawn from the scenario's random_seed and the throw); a Kalman filter (with the
    scenario's air drag when filter_drag and the drag is on) turns them into the ball's state
    and the predicted catch, handed on once min_measurements are in and the point's standard
    deviation in the catch plane is at most max_catch_sigma_m; the arm re-plans when the
    predicted catch point moves by more than replan_tolerance_m."""

    mode: str = "exact"
    rate_hz: float = 100.0
    latency_s: float = 0.03
    noise_m: float = 0.005
    dropout: float = 0.0
    filter_drag: bool = True
    replan_tolerance_m: float = 0.005
    min_measurements: int = 5  # before the filter predicts a catch
    max_catch_sigma_m: float = 0.02

    def validate(self) -> None:
        if self.mode not in SENSING_MODES:
            raise ValueError(
                f"sensing mode must be one of {list(SENSING_MODES)}, got {self.mode!r}"
            )
        checks = (
            ("rate_hz", self.rate_hz, 1.0, 1000.0),
            ("latency_s", self.latency_s, 0.0, 0.5),
            ("noise_m", self.noise_m, 0.0, 0.1),
            ("dropout", self.dropout, 0.0, 0.9),
            ("replan_tolerance_m", self.replan_tolerance_m, 0.0, 0.5),
            ("max_catch_sigma_m", self.max_catch_sigma_m, 1e-4, 1.0),
        )
        for name, value, low, high in checks:
            if not (math.isfinite(value) and low <= value <= high):
                raise ValueError(f"sensing {name} is {value}; it must be in [{low:g}, {high:g}]")
        if not 2 <= self.min_measurements <= 100:
            raise ValueError(
                f"sensing min_measurements must be in [2, 100], got {self.min_measurements}"
            )


__all__ = ["SENSING_MODES", "SensingConfig"]
