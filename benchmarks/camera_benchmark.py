"""Benchmark a camera's catch against a perfect-sensing catch of the same throw, in one run: wall
time of each simulation (its diagram built beforehand; best of --repeat, the runs interleaved so
that a busy machine slows both alike), real-time factors and the ratio. Prints figures; asserts
nothing (these machines are shared and noisy). The issue's goal: a noisy catch costs at most 1.5
times a perfect-sensing one.

    python benchmarks/camera_benchmark.py [--target 0.2 0.14] [--repeat 3] [--seed 0]
        [--time-step H] [--set YAML]

perfect: the Defaults scenario (the thesis's single exact measurement, one plan, no air);
camera: the Camera scenario (air drag, on the continuous plant as the ball joint's damping; 100
Hz, 30 ms, 5 mm; the filter, re-plans); the camera without noise, which isolates the cost of the
filter and the sensing systems; the camera in a vacuum (no drag on the plant, a vacuum filter);
the camera with the drag as a force on the plant's applied-force input (the AirDrag system, as
a discrete plant gets it), and with that force zero (Cd 0: the input wired, nothing pushing),
which isolate what the force input costs CENIC (catchbot.drag.JointDampingDrag says why).
Then the thesis's method (the Thesis scenario: its task-space cubics, an IK solve at each
control step, on the discrete plant) with its single exact measurement, and with the Camera
scenario's air and camera: its re-plans are one cubic each, the arm's follower solving the path
step by step (planning.TaskPathFollower); each is measured against the thesis's perfect row.
"""

import argparse
import copy

from catchbot.diagram import build_catch_diagram
from catchbot.experiment import Throw, scenario_for_throw, simulate_catch
from catchbot.scenario import load_scenario


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", nargs=2, type=float, default=[0.2, 0.14])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each; the best counts")
    parser.add_argument("--seed", type=int, default=0, help="the camera scenario's seed")
    parser.add_argument(
        "--time-step",
        type=float,
        default=None,
        help="run all three on a discrete plant at this step (s); default the "
        "scenarios' own continuous plant",
    )
    parser.add_argument(
        "--set",
        default=None,
        metavar="YAML",
        help="YAML applied on top of all three scenarios, e.g. the flat hand: "
        "'{grasp: {preshape_fraction: 0.0}}'",
    )
    args = parser.parse_args()
    throw = Throw.at_target(*args.target)

    scenarios = {
        "perfect": load_scenario(overrides=args.set),
        "camera": load_scenario("Camera", overrides=args.set),
        "camera, no noise": load_scenario("Camera", overrides=args.set),
        "camera, vacuum": load_scenario("Camera", overrides=args.set),
        "camera, drag force": load_scenario("Camera", overrides=args.set),
        "camera, zero force": load_scenario("Camera", overrides=args.set),
    }
    for name, scenario in scenarios.items():
        if name.startswith("camera"):
            scenario.random_seed = args.seed
    scenarios["camera, no noise"].sensing.noise_m = 0.0
    scenarios["camera, vacuum"].drag.enabled = False
    for name in ("camera, drag force", "camera, zero force"):
        scenarios[name].drag.on_continuous_plant = "applied_force"
    scenarios["camera, zero force"].drag.drag_coefficient = 0.0
    scenarios["thesis"] = load_scenario("Thesis", overrides=args.set)
    scenarios["thesis, camera"] = load_scenario("Thesis", overrides=args.set)
    scenarios["thesis, camera"].drag = copy.deepcopy(scenarios["camera"].drag)
    scenarios["thesis, camera"].sensing = copy.deepcopy(scenarios["camera"].sensing)
    scenarios["thesis, camera"].random_seed = args.seed
    against = {name: "thesis" if name.startswith("thesis") else "perfect" for name in scenarios}
    if args.time_step is not None:
        for scenario in scenarios.values():
            scenario.plant.time_step = args.time_step
    # Each row's diagram built once, outside the timing (run_catch's cache keeps two).
    for name, scenario in scenarios.items():
        scenario.validate()
        scenarios[name] = scenario_for_throw(scenario, throw)  # the draws run_catch gives it
    built = {name: build_catch_diagram(scenario) for name, scenario in scenarios.items()}
    best, results = {}, {}
    for name in ("perfect", "thesis"):  # warm-up: the IK's seeds
        simulate_catch(built[name], scenarios[name], throw)
    for _ in range(args.repeat):
        for name, scenario in scenarios.items():
            r = simulate_catch(built[name], scenario, throw).result
            best[name] = min(best.get(name, float("inf")), r.wall_time_s)
            results[name] = r

    print(f"throw at target {args.target}; best of {args.repeat} interleaved runs each")
    print(
        f"{'sensing':18s} {'sim s':>6s} {'wall s':>7s} {'RTF':>5s} {'ratio':>6s} "
        f"{'against':>8s} {'re-plans':>8s}  verdict"
    )
    for name, r in results.items():
        print(
            f"{name:18s} {r.sim_time_s:6.2f} {best[name]:7.2f} "
            f"{r.sim_time_s / best[name]:5.2f} {best[name] / best[against[name]]:6.2f} "
            f"{against[name]:>8s} {r.replans:8d}  {r.verdict}"
        )


if __name__ == "__main__":
    main()
