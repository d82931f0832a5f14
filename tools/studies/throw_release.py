"""What the ball does in the hand as a throw lets it go (docs/throw.md, "Why the release is off").

Runs one grid throw caught and thrown back (the defaults with a throw, or --scenario/--set), and
prints, at every integrator step of the last --window seconds before the ball's last touch and
10 ms after: the ball's speed against the palm frame origin's, the ball's place relative to it
(mm, W), the palm's and the digits' contact forces on the ball (N), then the palm's speed the
plan asked for against the arm's (from the 1 ms logs) and a summary line.

    python tools/studies/throw_release.py --target 0 0.14
    python tools/studies/throw_release.py --target 0 0.14 --set "{throw: {open_lead_s: 0.02}}"
"""

import argparse

import numpy as np

from catchbot.experiment import Throw, cached_catch_diagram, scenario_for_throw, simulate_catch
from catchbot.scenario import load_scenario
from catchbot.throwing.swing import palm_velocity_W


def ball_contact_forces(plant, plant_context) -> dict[str, np.ndarray]:
    """N, in W: the contact force on the ball from each body touching it (point contact)."""
    results = plant.get_contact_results_output_port().Eval(plant_context)
    forces: dict[str, np.ndarray] = {}
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        a = plant.get_body(info.bodyA_index()).name()
        b = plant.get_body(info.bodyB_index()).name()
        f = info.contact_force()  # on B, in W
        if "ball" in (a, b):
            other, sign = (a, 1.0) if b == "ball" else (b, -1.0)
            forces[other] = forces.get(other, np.zeros(3)) + sign * f
    return forces


def record_release(scenario, throw: Throw):
    """(the CatchRun, the steps' records: (t, p_ball, v_ball, p_palm, v_palm, forces))."""
    scenario = scenario_for_throw(scenario, throw)
    built = cached_catch_diagram(scenario)
    plant = built.plant
    ball = plant.GetBodyByName("ball", built.ball)
    palm = plant.GetFrameByName("palm_frame", built.arm)
    steps = []

    def after_each_step(root_context):
        pc = plant.GetMyContextFromRoot(root_context)
        X, V = plant.EvalBodyPoseInWorld(pc, ball), plant.EvalBodySpatialVelocityInWorld(pc, ball)
        Xp, Vp = palm.CalcPoseInWorld(pc), palm.CalcSpatialVelocityInWorld(pc)
        steps.append(
            (
                root_context.get_time(),
                X.translation().copy(),
                V.translational().copy(),
                Xp.translation().copy(),
                Vp.translational().copy(),
                ball_contact_forces(plant, pc),
            )
        )

    run = simulate_catch(built, scenario, throw, after_each_step=after_each_step)
    return run, steps


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", nargs=2, type=float, default=[0.0, 0.14], metavar=("X", "H"))
    parser.add_argument("--scenario", default="ThrowBack")
    parser.add_argument("--set", dest="overrides", default=None)
    parser.add_argument("--window", type=float, default=0.06, help="s before the release")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario, overrides=args.overrides)
    if not scenario.throw.enabled:
        parser.error("the scenario does not throw: add --set '{throw: {enabled: true}}'")
    run, steps = record_release(scenario, Throw.at_target(*args.target))
    r = run.result
    if r.throw_release_time_s is None:
        print(f"no release: {r.verdict} ({r.throw_note})")
        return 1
    t_r = r.throw_release_time_s
    print("t (s)   |v_ball| |v_palm| (m/s)  ball - palm (mm, W)   forces on the ball (N, W)")
    for t, p, v, pp, vp, forces in steps:
        if t_r - args.window <= t <= t_r + 0.01:
            f = " ".join(f"{k}:{np.round(x, 1).tolist()}" for k, x in sorted(forces.items()))
            rel = np.round((p - pp) * 1e3, 1).tolist()
            print(f"{t:.4f}  {np.linalg.norm(v):.3f}  {np.linalg.norm(vp):.3f}  {rel}  {f}")
    t, qd, q = run.t, run.q_desired, run.q
    dqd, dq = np.gradient(qd, t, axis=0), np.gradient(q, t, axis=0)
    print("t (s)   palm speed asked / made (m/s, the 1 ms logs)")
    for i in np.flatnonzero((t >= t_r - args.window) & (t <= t_r + 0.01))[::4]:
        asked = np.linalg.norm(palm_velocity_W(qd[i], dqd[i]))
        made = np.linalg.norm(palm_velocity_W(q[i], dq[i]))
        print(f"{t[i]:.3f}  {asked:.3f}  {made:.3f}")
    print(
        f"release at {t_r:.4f} s: ball {r.throw_release_speed_m_s:.3f} m/s against the plan's "
        f"{r.throw_planned_speed_m_s:.3f}, {r.throw_direction_error_deg:.2f} deg off, spin "
        f"{r.throw_spin_rad_s:.1f} rad/s; landed {r.throw_error_m:.3f} m from the target"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
