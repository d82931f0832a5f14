"""What the ball's first touch of the hand does, throw by throw, under each contact model: its
bounce off the palm and how hard the digits then stop it (catchbot.touch). Prints a markdown
table; asserts nothing.

    python tools/studies/touch_forces.py docs/hydro_window_losses.csv --scenario Camera \\
        --catch-point path --contact point hydroelastic

    python tools/studies/touch_forces.py docs/hydro_window_losses.csv \
        --set "{contact: {digit_bones: false}}"  # the digits pad all through

THROWS is a throws file (test, px, py, pz, vx, vy, vz: tools/studies/map_throws.py writes them). The
columns: the verdict; `rebound` the catch's own rebound_mm (the ball's rise along the palm
normal in the 0.1 s after the touch, catchbot.metrics); then the palm's bounce: the normal
speed in and out (m/s, relative to the moving palm), their ratio e, the contact's length and
its peak normal force; then, in the 30 ms after the palm let go, the digit part that pushed
hardest and its peak force, and the ball's rise along z_P in that time."""

import argparse
import copy
import sys
from pathlib import Path

from catchbot.batch import throws_from_file
from catchbot.experiment import cached_catch_diagram, run_catch, scenario_for_throw
from catchbot.scenario import load_scenario
from catchbot.touch import TouchRecorder, first_bounce


def touch_row(scenario, throw) -> dict:
    """The catch's verdict and rebound and its FirstBounce, run under `scenario`."""
    built = cached_catch_diagram(scenario_for_throw(scenario, throw))  # what run_catch runs
    recorder = TouchRecorder(built.plant, built.ball, built.arm)
    result = run_catch(scenario, throw, after_each_step=recorder).result
    return {
        "verdict": result.verdict,
        "rebound_mm": result.rebound_mm,
        "bounce": first_bounce(recorder.record),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("throws", type=Path)
    parser.add_argument("--scenario", default="Camera")
    parser.add_argument("--catch-point", choices=("plane", "path"), default="path")
    parser.add_argument(
        "--set",
        dest="overrides",
        metavar="YAML",
        help="YAML applied over the scenario, as catchbot's --set",
    )
    parser.add_argument(
        "--contact", nargs="+", choices=("point", "hydroelastic"), default=["point", "hydroelastic"]
    )
    args = parser.parse_args(argv)
    try:
        throws = throws_from_file(args.throws)
        scenario = load_scenario(args.scenario, overrides=args.overrides)
    except (ValueError, KeyError, FileNotFoundError) as e:
        print(f"touch_forces: {e}", file=sys.stderr)
        return 2
    print(
        "| test | contact | verdict | rebound (mm) | in (m/s) | out (m/s) | e | contact (ms) "
        "| palm peak (N) | digit part | its peak (N) | rise in 30 ms (mm) |"
    )
    print("| --- |" + " --- |" * 11)
    for item in throws:
        for model in args.contact:
            run = copy.deepcopy(scenario)
            run.plan.catch_point = args.catch_point
            run.contact.model = model
            row = touch_row(run, item.throw)
            b = row["bounce"]
            rebound = "-" if row["rebound_mm"] is None else f"{row['rebound_mm']:.1f}"
            if b is None:
                print(f"| {item.test} | {model} | {row['verdict']} | {rebound} |" + " - |" * 8)
                continue
            print(
                f"| {item.test} | {model} | {row['verdict']} | {rebound} | {b.speed_in:.2f} "
                f"| {b.speed_out:.2f} | {b.restitution:.3f} | {1e3 * b.contact_s:.2f} "
                f"| {b.peak_palm_force_N:.0f} | {b.peak_digit or '-'} "
                f"| {b.peak_digit_force_N:.0f} | {1e3 * b.rise_m:.1f} |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
