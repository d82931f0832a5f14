"""How well the waist follows its turn: for throws of a CSV (a map's lost61.csv, say), one catch
each in a scenario with a waist, the verdict, the turn the planner chose, and the waist's yaw
error from its planned motion (deg) at the catch time and at worst before it.

    python tools/studies/waist_tracking.py docs/region_body/lost61.csv --tests 95 169
    python tools/studies/waist_tracking.py docs/region_body/lost61.csv --tests 95 169 \\
        --set "{waist: {kp: 3000, kd: 150}}"

The scenario is --scenario's (Camera) with the catch point on the path and --set on top.
"""

import argparse
import csv
import math
import sys

import numpy as np

from catchbot.experiment import Throw, cached_catch_diagram, scenario_for_throw, simulate_catch
from catchbot.scenario import load_scenario


def track(scenario, throw) -> dict:
    """One catch of throw, with the waist's yaw and its planned yaw at every step."""
    scenario = scenario_for_throw(scenario, throw)
    built = cached_catch_diagram(scenario)
    plant, source, body = built.plant, built.trajectory_source, built.scene.body
    if body is None or not plant.num_actuators(body):
        raise SystemExit("waist_tracking.py: the scenario has no waist (waist.limit_deg 0)")
    steps = []

    def each(root):
        record = source.record(source.GetMyContextFromRoot(root))
        yaw = plant.GetPositions(plant.GetMyContextFromRoot(root), body)[0]
        planned = record.waist.value(root.get_time())[0, 0] if record.waist is not None else 0.0
        steps.append((root.get_time(), yaw, planned))

    result = simulate_catch(built, scenario, throw, after_each_step=each).result
    t, yaw, planned = np.array(steps).T
    out = {"verdict": result.verdict, "cause": result.loss_cause, "turn_deg": result.waist_yaw_deg}
    if result.catch_time_s is not None:
        i = min(int(np.searchsorted(t, result.catch_time_s)), len(t) - 1)
        err = np.degrees(yaw - planned)
        out["error_at_catch_deg"] = float(err[i])
        out["max_error_before_deg"] = float(np.max(np.abs(err[: i + 1])))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("throws", help="a CSV of throws (test, px, py, pz, vx, vy, vz)")
    parser.add_argument("--tests", nargs="+", required=True, help="the tests to run")
    parser.add_argument("--scenario", default="Camera")
    parser.add_argument("--set", default="{}", help="YAML overrides on top")
    args = parser.parse_args(argv)
    over = args.set.strip()
    if not (over.startswith("{") and over.endswith("}")):
        parser.error("--set must be a YAML mapping in braces, e.g. '{waist: {kp: 3000}}'")
    inner = over[1:-1].strip()
    scenario = load_scenario(
        args.scenario,
        overrides="{plan: {catch_point: path}" + (", " + inner if inner else "") + "}",
    )
    rows = {r["test"]: r for r in csv.DictReader(open(args.throws, newline=""))}
    missing = [t for t in args.tests if t not in rows]
    if missing:
        parser.error(f"tests {missing} are not in {args.throws}")
    print("| test | verdict | turn (deg) | yaw error at the catch (deg) | worst before (deg) |")
    print("| --- | --- | --- | --- | --- |")
    for test in args.tests:
        r = rows[test]
        throw = Throw(
            [float(r[k]) for k in ("px", "py", "pz")], [float(r[k]) for k in ("vx", "vy", "vz")]
        )
        out = track(scenario, throw)
        at, worst = (
            out.get("error_at_catch_deg", math.nan),
            out.get("max_error_before_deg", math.nan),
        )
        verdict = out["verdict"] + (f" ({out['cause']})" if out["cause"] else "")
        print(f"| {test} | {verdict} | {out['turn_deg']:g} | {at:.3f} | {worst:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
