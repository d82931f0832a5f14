"""The ball's restitution on the palm against the plant's time step, and the same contact law
solved without a time step (the reference). Prints a table; asserts nothing.

    python benchmarks/restitution_vs_step.py [--speed 5] [--steps 2e-3 1e-3 5e-4 2.5e-4 1e-4]

Point contact only: its law is known in closed form. Drake combines the ball's and the palm's
point stiffnesses in series and weights each Hunt-Crossley dissipation by the other body's
stiffness; the reference integrates m x'' = -k x (1 + d x') (x the penetration) with scipy's
solve_ivp to 1e-10 and reads the rebound speed when the penetration returns to zero. The
palm is welded (the arm's joints locked, gravity off), as in measure_palm_restitution."""

import argparse

from catchbot.bounce import point_law_bounce
from catchbot.contact import MATERIALS, MODEL_MATERIALS, combine
from catchbot.experiment import measure_palm_restitution
from catchbot.scenario import load_scenario


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed", type=float, default=5.0, help="impact speed, m/s")
    parser.add_argument("--steps", type=float, nargs="+", default=[2e-3, 1e-3, 5e-4, 2.5e-4, 1e-4])
    args = parser.parse_args(argv)
    scenario = load_scenario("Discrete")  # its step is set below
    k, d = combine(MATERIALS[MODEL_MATERIALS["ball"]], MATERIALS[MODEL_MATERIALS["hand"]])
    reference = point_law_bounce(k, d, args.speed)
    e_ref, t_contact, x_max = (
        reference.restitution,
        reference.contact_time_s,
        reference.compression_m,
    )
    print(
        f"ball on the palm at {args.speed:g} m/s, point contact (k = {k:.4g} N/m, "
        f"d = {d:.3g} s/m combined)"
    )
    print(
        f"without a time step: restitution {e_ref:.3f}, contact {1e3 * t_contact:.1f} ms, "
        f"compression {1e3 * x_max:.1f} mm"
    )
    print("| step (ms) | restitution | minus the reference |")
    print("| --- | --- | --- |")
    for h in args.steps:
        scenario.plant.time_step = h
        e = measure_palm_restitution(scenario, speed=args.speed)
        print(f"| {1e3 * h:g} | {e:.3f} | {e - e_ref:+.3f} |")


if __name__ == "__main__":
    main()
