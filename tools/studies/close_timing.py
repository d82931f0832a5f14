"""When the ball first touched the hand against when the hand was told to close, for a map's or a
grid's reached throws: the measure that says whether a touch reflex (closing at the first touch
when the prediction was late) could catch more. A reflex closes the hand sooner only where the
ball touched it before its close command.

    python tools/studies/close_timing.py OUT/results.csv [--close-lead S]

OUT is a `catchbot region` or `catchbot grid` folder. The close command is at the final plan's
catch time less grasp.close_lead_s (Scenario.phases), read from OUT/scenario.yaml unless given.
Prints, for the caught and the lost reached throws (by loss cause too): how many touched the
hand, how many before the close command, and the touch's time after it (ms: min, median, max),
with the least closed digit's closure at the touch (0 open, 1 round the ball).
"""

import argparse
import csv
import math
import statistics
import sys
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from catchbot.losses import NOT_REACHED
from catchbot.scenario import Scenario


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


def timing_rows(rows: list[dict], close_lead_s: float) -> list[tuple[str, float, float]]:
    """[(group, touch after the close command in ms, closure at the touch)] of the reached
    throws that touched the hand; group "caught" or "lost: CAUSE"."""
    out = []
    for r in rows:
        if r["verdict"] in NOT_REACHED or not r["verdict"]:
            continue
        touch, catch = _float(r["impact_time_s"]), _float(r["catch_time_s"])
        if math.isnan(touch) or math.isnan(catch):
            continue
        group = "caught" if r["verdict"] == "caught" else f"lost: {r['loss_cause'] or '?'}"
        after_ms = 1e3 * (touch - (catch - close_lead_s))
        out.append((group, after_ms, _float(r.get("digit_closure_at_arrival", ""))))
    return out


def summary(timings: list[tuple[str, float, float]]) -> list[str]:
    """The printed table's lines: all caught, all lost, then each loss cause."""
    groups: dict[str, list[tuple[float, float]]] = {}
    for group, after, closure in timings:
        groups.setdefault(group, []).append((after, closure))
        if group != "caught":
            groups.setdefault("lost", []).append((after, closure))
    lines = [
        "group | touched | before the close | touch after the close, ms: min / median / max"
        " | closure at the touch, median"
    ]
    order = ["caught", "lost"] + sorted(g for g in groups if g.startswith("lost: "))
    for name in (g for g in order if g in groups):
        after = [a for a, _ in groups[name]]
        closure = [c for _, c in groups[name] if not math.isnan(c)]
        lines.append(
            f"{name} | {len(after)} | {sum(a < 0.0 for a in after)} | "
            f"{min(after):.1f} / {statistics.median(after):.1f} / {max(after):.1f} | "
            + (f"{statistics.median(closure):.2f}" if closure else "-")
        )
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="a region or grid folder's results.csv")
    parser.add_argument("--close-lead", type=float, help="s (default: the folder's scenario's)")
    args = parser.parse_args(argv)
    try:
        with open(args.results, newline="") as f:
            rows = list(csv.DictReader(f))
        lead = args.close_lead
        if lead is None:
            scenario_file = str(args.results.parent / "scenario.yaml")
            lead = yaml_load_typed(schema=Scenario, filename=scenario_file).grasp.close_lead_s
    except (OSError, RuntimeError, ValueError, KeyError) as e:
        print(f"close_timing: {e}", file=sys.stderr)
        return 2
    timings = timing_rows(rows, lead)
    if not timings:
        print("close_timing: no reached throw touched the hand", file=sys.stderr)
        return 2
    print(f"{args.results}: the close command {1e3 * lead:.0f} ms before the plan's catch time")
    print("\n".join(summary(timings)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
