"""The digits' pad numbers that put each contact model's bounce on a digit at Hertz's ratio to
its bounce on the flat pad: the point stiffness (N/m, point contact) and the hydroelastic
modulus (Pa) for which the ball, thrown at --speed (default 3 m/s, about the speed at which the
rebounding ball meets the digits in a catch), compresses a welded 9 mm digit of pad
catchbot.bounce.hertz_digit_ratio() times as deep as the flat pad of the models' padding, under
CENIC at the default accuracy. Bisection on the logarithm; prints each trial and the result.
The digits have no bone here: the ratio is Hertz's between two half-spaces' shapes.

    python tools/studies/calibrate_digits.py [--speed 3]

Its results are a study's (`--set "{contact: {digits: {point_stiffness: K,
hydroelastic_modulus: E}}}"`), not the models' numbers.
"""

import argparse
import math
import sys

from catchbot.bounce import hertz_digit_ratio, simulate_bounce
from catchbot.contact import MATERIALS, MaterialOverride
from catchbot.scenario import DEFAULT_ACCURACY

FIELDS = {"point": "point_stiffness", "hydroelastic": "hydroelastic_modulus"}


def digit_compression(model: str, value: float, speed: float) -> float:
    """m; the ball's compression of a digit whose pad has `value` in the model's field."""
    override = MaterialOverride(**{FIELDS[model]: value})
    return simulate_bounce(
        "padding",
        model,
        speed,
        0.0,
        accuracy=DEFAULT_ACCURACY,
        shape="digit",
        surface_override=override,
    ).compression_m


def calibrate(model: str, speed: float, trials: int = 10) -> float:
    """The pad's value (N/m or Pa) at which the digit's compression is Hertz's ratio times the
    flat pad's, to about 0.3 % (ten halvings of a factor of 16)."""
    flat = simulate_bounce("padding", model, speed, 0.0, accuracy=DEFAULT_ACCURACY)
    target = hertz_digit_ratio() * flat.compression_m
    base = getattr(MATERIALS["padding"], FIELDS[model])
    low, high = base / 4.0, base * 4.0  # a stiffer pad compresses less
    print(
        f"{model}: the flat pad {1e3 * flat.compression_m:.2f} mm at {speed:g} m/s, Hertz's "
        f"digit {1e3 * target:.2f} mm ({FIELDS[model]} of the pads: {base:g})"
    )
    for _ in range(trials):
        mid = math.sqrt(low * high)
        x = digit_compression(model, mid, speed)
        print(f"   {FIELDS[model]} {mid:.4g}: {1e3 * x:.2f} mm")
        if x > target:
            low = mid
        else:
            high = mid
    return math.sqrt(low * high)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed", type=float, default=3.0, help="m/s (default 3)")
    args = parser.parse_args(argv)
    if not 0.5 <= args.speed <= 4.0:
        print(
            f"calibrate_digits: --speed must be in [0.5, 4] m/s (faster, a digit of pad "
            f"alone lets the ball through under hydroelastic contact), got {args.speed}",
            file=sys.stderr,
        )
        return 2
    for model in FIELDS:
        print(f"=> {model}: {FIELDS[model]} {calibrate(model, args.speed):.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
