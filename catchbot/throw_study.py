"""The throw study: how near the arm throws the caught ball to targets over distance and height.
The grid's centre throw is caught each time, and thrown back to (x, d, z) in W for every target
distance d in front of the shoulder and height z (hip to above the head): one batch of
catchbot.batch (results.csv written as each throw finishes, a lock, --resume), each throw a
full catch and throw with its own throw_to. Writes throw_study.csv, throw_study.md and
throw_study.png (the landing error against the distance, a line per height) beside it."""

import csv
import dataclasses
import math
import statistics
from pathlib import Path

import numpy as np

from catchbot.batch import BatchThrow, run_batch
from catchbot.experiment import Throw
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
    "throw_release_residual_0",
    "throw_release_residual_1",
    "throw_release_residual_2",
    "throw_torque_ratio_swing",
    "throw_torque_ratio_follow_through",
    "throw_note",
)


def study_throws(
    distances=DEFAULT_DISTANCES_M,
    heights=DEFAULT_HEIGHTS_M,
    x: float = 0.2,
    catch_target=(0.2, 0.14),
) -> list[BatchThrow]:
    """The study's throws: the grid's catch at catch_target (x, h), thrown back to (x, d, z)
    for every distance d and height z (m, W), numbered 1, 2, ... distance by distance."""
    catch = Throw.at_target(*catch_target)
    targets = [(float(d), float(z)) for d in distances for z in heights]
    return [
        BatchThrow(k + 1, dataclasses.replace(catch, throw_to=[float(x), d, z]))
        for k, (d, z) in enumerate(targets)
    ]


def study_row(row: dict) -> dict:
    """A results.csv row (strings, as catchbot.batch keeps them) as the study's row."""

    def number(name):
        return float(row[name]) if row.get(name) not in (None, "") else None

    out = {"distance_m": float(row["throw_to_1"]), "height_m": float(row["throw_to_2"])}
    out["verdict"] = row["verdict"]
    out.update({name: number(name) for name in COLUMNS[3:-1]})
    out["throw_note"] = row.get("throw_note") or row.get("error") or None
    return out


def run_throw_study(
    scenario: Scenario,
    out_dir: Path,
    distances=DEFAULT_DISTANCES_M,
    heights=DEFAULT_HEIGHTS_M,
    x: float = 0.2,
    catch_target=(0.2, 0.14),
    workers: int | None = None,
    resume: bool = False,
    overwrite: bool = True,
    executor=None,
    progress: bool = True,
) -> list[dict]:
    """One row per target (distance, height): the throw's verdict and measurements, from the
    batch of study_throws run into out_dir (catchbot.batch.run_batch: its BatchError and
    BatchFailed, and its resume and overwrite rules)."""
    scenario = dataclasses.replace(
        scenario, throw=dataclasses.replace(scenario.throw, enabled=True)
    )
    scenario.validate()
    rows = run_batch(
        study_throws(distances, heights, x, catch_target),
        scenario,
        Path(out_dir),
        executor=executor,
        workers=workers,
        resume=resume,
        progress=progress,
        overwrite=overwrite,
    )
    return [study_row(r) for r in rows]


def median_errors(rows: list[dict]) -> dict[float, float]:
    """m: the median landing error over the heights at each distance (m), a throw that did not
    come down counting as infinitely far."""
    errors: dict[float, list[float]] = {}
    for r in rows:
        e = r["throw_error_m"]
        errors.setdefault(r["distance_m"], []).append(float("inf") if e is None else e)
    return {d: statistics.median(errors[d]) for d in sorted(errors)}


def band_within(rows: list[dict], error_m: float = STUDY_ERROR_M) -> tuple[float, float] | None:
    """(nearest, farthest) m: the longest run of consecutive studied distances whose median
    landing error is under error_m (of equal runs, the nearest); None if at no distance."""
    best: list[float] = []
    run: list[float] = []
    for distance, median in median_errors(rows).items():
        run = run + [distance] if median < error_m else []
        if len(run) > len(best):
            best = run
    return (best[0], best[-1]) if best else None


#: A throw whose residual is this many times the fit's median distance from the line is left
#: out of it (a release on another branch of the release configuration; docs/throw.md).
OUTLIER_FACTOR = 5.0
#: ... and at least this far (per m/s of the palm's speed: a line fitted to rounding keeps all).
OUTLIER_FLOOR = 0.01


def release_residual(rows: list[dict]):
    """The measured release residual (the palm's frame, per m/s) over the rows whose ball left
    the hand, fitted as a + b s over their planned release speed s (m/s; numpy least squares),
    refitted without the throws more than OUTLIER_FACTOR times the median distance (the
    residual's norm) from the line and over OUTLIER_FLOOR, one at a time, the farthest first,
    while 3 are left: (a, b, the fit's rms residual: 3 numbers each; n fitted; the (distance,
    height) of those left out); None if fewer than 2 throws left the hand or their speeds are
    all the same."""
    names = [f"throw_release_residual_{k}" for k in range(3)]
    done = [r for r in rows if r.get(names[0]) is not None]
    speeds = np.array([r["throw_planned_speed_m_s"] for r in done], dtype=float)
    if len(done) < 2 or np.ptp(speeds) == 0.0:
        return None
    R = np.array([[r[k] for k in names] for r in done], dtype=float)
    A = np.column_stack([np.ones_like(speeds), speeds])
    kept = np.ones(len(done), dtype=bool)
    while True:
        (a, b), *_ = np.linalg.lstsq(A[kept], R[kept], rcond=None)
        distance = np.linalg.norm(R - A @ np.vstack([a, b]), axis=1)
        worst = int(np.argmax(np.where(kept, distance, -1.0)))
        median = float(np.median(distance[kept]))
        if kept.sum() <= 3 or distance[worst] <= max(OUTLIER_FACTOR * median, OUTLIER_FLOOR):
            break
        kept[worst] = False
    rms = np.sqrt(np.mean((R[kept] - A[kept] @ np.vstack([a, b])) ** 2, axis=0))
    left_out = [(done[i].get("distance_m"), done[i].get("height_m")) for i in np.flatnonzero(~kept)]
    return a.tolist(), b.tolist(), rms.tolist(), int(kept.sum()), left_out


def write_throw_study(rows: list[dict], out: Path) -> str:
    """throw_study.csv, .md and .png in out; returns the table (Markdown)."""
    out = Path(out)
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
    medians = median_errors(rows)
    band = band_within(rows)
    lines.append("")
    lines.append(
        "The landing error: from the target to where the ball came down through its height; "
        "* not thrown (missed, or no throw within the arm's limits). "
        f"{sum(r['verdict'] == 'thrown' for r in rows)} of {len(rows)} thrown. "
        "The median error over the heights: "
        + ", ".join(
            f"{d:g} m " + (f"{100 * m:.1f} cm" if math.isfinite(m) else "none down")
            for d, m in medians.items()
        )
        + f"; under {100 * STUDY_ERROR_M:.0f} cm "
        + (
            "at no distance studied."
            if band is None
            else f"at {band[0]:g} m."
            if band[0] == band[1]
            else f"from {band[0]:g} to {band[1]:g} m."
        )
    )
    residual = release_residual(rows)
    if residual is not None:
        a, b, rms, n, left_out = residual

        def listed(values):
            return "[" + ", ".join(f"{v:.4f}" for v in values) + "]"

        lines.append("")
        lines.append(
            "The release's residual (the ball's velocity as it left the hand less the palm's "
            "planned one, in the palm's frame, per m/s of the palm's speed), fitted as a + b s "
            f"over the planned release speed s of the {n} throws that left the hand"
            + (
                f" ({len(left_out)} left out, over {OUTLIER_FACTOR:g} x the median distance from "
                "the line: " + ", ".join(f"{d:g} m at {h:+.2f} m" for d, h in left_out) + ")"
                if left_out
                else ""
            )
            + f": throw: {{release_residual: {listed(a)}, release_residual_slope: {listed(b)}}} "
            f"(rms {listed(rms)})."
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
    "band_within",
    "median_errors",
    "release_residual",
    "run_throw_study",
    "study_row",
    "study_throws",
    "write_throw_study",
]
