"""The throw study: how near the arm throws the caught ball to targets over distance and height.
The grid's centre throw is caught each time, and thrown back to (x, d, z) in W for every target
distance d in front of the shoulder and height z (hip to above the head); each a full catch and
throw (catchbot.experiment.run_catch). Writes throw_study.csv, throw_study.md and
throw_study.png (the landing error against the distance, a line per height)."""

import concurrent.futures
import csv
import dataclasses
import multiprocessing
import statistics
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from catchbot.experiment import Throw, run_catch
from catchbot.scenario import Scenario

#: m in front of the shoulder (y_W) of the study's targets, and their heights (z_W): the hip,
#: the shoulder's and above the head.
DEFAULT_DISTANCES_M = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
DEFAULT_HEIGHTS_M = (-0.45, 0.0, 0.45)
#: m: the median landing error the study's stated range is measured against.
STUDY_ERROR_M = 0.10

COLUMNS = (
    "distance_m",
    "height_m",
    "verdict",
    "throw_error_m",
    "throw_release_speed_m_s",
    "throw_planned_speed_m_s",
    "throw_direction_error_deg",
    "throw_spin_rad_s",
    "throw_torque_ratio_swing",
    "throw_torque_ratio_follow_through",
    "throw_note",
)


def _one(args) -> dict:
    scenario, x, distance, height, catch_target = args
    if isinstance(scenario, str):  # (from a worker process: Drake's configs do not pickle)
        scenario = yaml_load_typed(schema=Scenario, data=scenario)
    result = run_catch(scenario, Throw.at_target(*catch_target)).result
    row = {"distance_m": distance, "height_m": height}
    row.update({k: getattr(result, k) for k in COLUMNS[2:]})
    return row


def run_throw_study(
    scenario: Scenario,
    distances=DEFAULT_DISTANCES_M,
    heights=DEFAULT_HEIGHTS_M,
    x: float = 0.2,
    catch_target=(0.2, 0.14),
    workers: int = 1,
) -> list[dict]:
    """One row per target (distance, height): the throw's verdict and measurements."""
    jobs = []
    for distance in distances:
        for height in heights:
            s = dataclasses.replace(scenario)
            s.throw = dataclasses.replace(
                scenario.throw, enabled=True, target_m=[x, distance, height]
            )
            s.validate()
            jobs.append((s, x, float(distance), float(height), tuple(catch_target)))
    if workers <= 1:
        return [_one(j) for j in jobs]
    jobs = [(yaml_dump_typed(j[0], schema=Scenario), *j[1:]) for j in jobs]
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(workers, mp_context=context) as pool:
        return list(pool.map(_one, jobs))


def reach_within(rows: list[dict], error_m: float = STUDY_ERROR_M) -> float | None:
    """m: the largest distance up to which, at every distance, the median landing error over
    the heights is under error_m (a throw that did not come down counts as infinitely far);
    None if not even the nearest."""
    reach = None
    for distance in sorted({r["distance_m"] for r in rows}):
        errors = [
            r["throw_error_m"] if r["throw_error_m"] is not None else float("inf")
            for r in rows
            if r["distance_m"] == distance
        ]
        if statistics.median(errors) >= error_m:
            break
        reach = distance
    return reach


def write_throw_study(rows: list[dict], out: Path) -> str:
    """throw_study.csv, .md and .png in out; returns the table (Markdown)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "throw_study.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    heights = sorted({r["height_m"] for r in rows})
    distances = sorted({r["distance_m"] for r in rows})
    cell = {(r["distance_m"], r["height_m"]): r for r in rows}

    def text(r):
        e = r["throw_error_m"]
        return (f"{100 * e:.1f} cm" if e is not None else "-") + (
            "" if r["verdict"] == "thrown" else " *"
        )

    lines = [
        "| distance (m) | " + " | ".join(f"height {h:+.2f} m" for h in heights) + " |",
        "| --- | " + " | ".join("---" for _ in heights) + " |",
    ]
    for d in distances:
        lines.append(f"| {d:g} | " + " | ".join(text(cell[d, h]) for h in heights) + " |")
    reach = reach_within(rows)
    lines.append("")
    lines.append(
        "The landing error: from the target to where the ball came down through its height; "
        "* not thrown (missed, or no throw within the arm's limits). The median error over the "
        f"heights stays under {100 * STUDY_ERROR_M:.0f} cm up to "
        + (f"{reach:g} m." if reach is not None else "no distance studied.")
    )
    table = "\n".join(lines)
    (out / "throw_study.md").write_text(table + "\n")
    _figure(rows, heights, out / "throw_study.png")
    return table


def _figure(rows, heights, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for h in heights:
        pts = sorted(
            (r["distance_m"], r["throw_error_m"])
            for r in rows
            if r["height_m"] == h and r["throw_error_m"] is not None
        )
        if pts:
            ax.plot(
                *zip(*[(d, 100 * e) for d, e in pts]), marker="o", label=f"target height {h:+.2f} m"
            )
    ax.axhline(100 * STUDY_ERROR_M, color="grey", linestyle="--", linewidth=1)
    ax.set_xlabel("target distance in front of the shoulder (m)")
    ax.set_ylabel("landing error (cm)")
    ax.set_title("Throw back: landing error against the target's distance and height")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


__all__ = [
    "DEFAULT_DISTANCES_M",
    "DEFAULT_HEIGHTS_M",
    "reach_within",
    "run_throw_study",
    "write_throw_study",
]
