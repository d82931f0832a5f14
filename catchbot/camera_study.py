"""The grid seen by a camera, over seeds, noise levels and rates: how many throws are caught and
how well the filter predicted the catch (catchbot camera-study).

Each (noise, rate, seed) is one batch of the 30 grid throws (catchbot.batch.run_batch) in a
folder of its own, so a study is resumable like a grid, and each throw draws its own noise from
the seed (catchbot.experiment.throw_seed)."""

import copy
import dataclasses
import math
from pathlib import Path

import numpy as np

from catchbot.batch import check_fresh, default_executor, grid_throws, run_batch

DEFAULT_SEEDS = tuple(range(10))
#: The issue's table: noise 0, 2, 5, 10 mm per axis; 50, 100, 200 Hz.
TABLE_NOISES_MM = (0.0, 2.0, 5.0, 10.0)
TABLE_RATES_HZ = (50.0, 100.0, 200.0)
LEAD = "0.3"  # s before the contact: the prediction-error measure


@dataclasses.dataclass
class StudyCell:
    """The rows of every seed's grid at one noise level and rate."""

    noise_mm: float
    rate_hz: float
    rows: list[dict]  # every throw of every seed (CSV rows: strings)

    def caught(self) -> int:
        return sum(r.get("caught") == "True" for r in self.rows)

    def lead_errors_mm(self) -> np.ndarray:
        """The prediction errors LEAD s before the contact (mm), of the throws that have one."""
        key = f"prediction_error_by_lead_mm_{LEAD}"
        return np.array([float(r[key]) for r in self.rows if r.get(key) not in (None, "")])

    def summary(self) -> dict:
        errors = self.lead_errors_mm()
        last = np.array(
            [
                float(r["catch_prediction_error_mm"])
                for r in self.rows
                if r.get("catch_prediction_error_mm") not in (None, "")
            ]
        )
        replans = [float(r["replans"]) for r in self.rows if r.get("replans") not in (None, "")]
        wall = [
            float(r["wall_time_s"]) for r in self.rows if r.get("wall_time_s") not in (None, "")
        ]
        failed = sorted(
            {r.get("verdict") or "error" for r in self.rows if r.get("caught") != "True"}
        )
        return {
            "noise_mm": self.noise_mm,
            "rate_hz": self.rate_hz,
            "caught": self.caught(),
            "throws": len(self.rows),
            "not_caught": {
                v: sum(
                    (r.get("verdict") or "error") == v
                    for r in self.rows
                    if r.get("caught") != "True"
                )
                for v in failed
            },
            "lead_error_p95_mm": float(np.percentile(errors, 95)) if errors.size else math.nan,
            "lead_error_median_mm": float(np.median(errors)) if errors.size else math.nan,
            "lead_error_under_10mm": (float(np.mean(errors < 10.0)) if errors.size else math.nan),
            "last_plan_error_max_mm": float(last.max()) if last.size else math.nan,
            "replans_mean": float(np.mean(replans)) if replans else math.nan,
            "wall_mean_s": float(np.mean(wall)) if wall else math.nan,
        }


def cell_scenario(scenario, noise_mm: float, rate_hz: float, seed: int):
    """The scenario with the camera at noise_mm (per axis) and rate_hz, seeded with seed."""
    s = copy.deepcopy(scenario)
    s.sensing.mode = "camera"
    s.sensing.noise_m = 1e-3 * noise_mm
    s.sensing.rate_hz = rate_hz
    s.random_seed = int(seed)
    s.validate()
    return s


def cell_folder(out_dir: Path, noise_mm: float, rate_hz: float, seed: int) -> Path:
    return Path(out_dir) / f"noise{noise_mm:g}mm_{rate_hz:g}Hz" / f"seed{seed}"


def check_cells(scenario, out_dir: Path, seeds, noises_mm=None, rates_hz=None) -> list:
    """The (noise, rate, seed) cells of a study, each with its folder; ValueError for a noise,
    rate or seed given twice, or for two cells whose folders are one (5 and 5.0000001 mm are
    both noise5mm): the second would restart the first's results."""
    noises = [float(n) for n in noises_mm] if noises_mm else [1e3 * scenario.sensing.noise_m]
    rates = [float(r) for r in rates_hz] if rates_hz else [scenario.sensing.rate_hz]
    for option, values in (("--noises-mm", noises), ("--rates-hz", rates), ("--seeds", seeds)):
        twice = sorted({v for v in values if list(values).count(v) > 1})
        if twice:
            raise ValueError(f"{option} repeats {' '.join(f'{v:g}' for v in twice)}")
    cells, folders = [], {}
    for n in noises:
        for r in rates:
            for seed in seeds:
                folder = cell_folder(out_dir, n, r, seed)
                other = folders.setdefault(folder, (n, r, seed))
                if other != (n, r, seed):
                    raise ValueError(
                        f"noise {other[0]!r} mm, {other[1]!r} Hz and noise {n!r} mm, {r!r} Hz "
                        f"(seed {seed}) would share the folder {folder}: give noises and rates "
                        "that differ in their folder names"
                    )
                cells.append((n, r, seed, folder))
    return cells


def run_study(
    scenario,
    out_dir: Path,
    seeds=DEFAULT_SEEDS,
    noises_mm=None,
    rates_hz=None,
    throws=None,
    workers: int | None = None,
    resume: bool = False,
    executor=None,
    progress=None,
    overwrite: bool = True,
) -> list[StudyCell]:
    """Every (noise, rate) cell over every seed (noises_mm, rates_hz: the scenario's own when
    None). throws: BatchThrows (the thesis grid by default). progress(text), if given, is told
    as each batch finishes. ValueError (check_cells), or without resume and overwrite a
    BatchError for a cell's folder that holds a batch already, before anything runs."""
    throws = throws if throws is not None else grid_throws()
    cells_to_run = check_cells(scenario, out_dir, seeds, noises_mm, rates_hz)
    noises = list(dict.fromkeys(n for n, _, _, _ in cells_to_run))
    rates = list(dict.fromkeys(r for _, r, _, _ in cells_to_run))
    scenarios = {
        (n, r, seed): cell_scenario(scenario, n, r, seed)  # all checked before a run
        for n, r, seed, _ in cells_to_run
    }
    if not (resume or overwrite):
        for *_, folder in cells_to_run:
            check_fresh(folder)
    own = executor is None
    executor = executor or default_executor(workers)  # one pool for every batch
    cells = []
    try:
        for noise in noises:
            for rate in rates:
                rows = []
                for seed in seeds:
                    batch = run_batch(
                        throws,
                        scenarios[(noise, rate, seed)],
                        cell_folder(out_dir, noise, rate, seed),
                        executor=executor,
                        resume=resume,
                        progress=False,
                        overwrite=overwrite,
                    )
                    rows += [dict(r, seed=str(seed)) for r in batch]
                    if progress:
                        caught = sum(r.get("caught") == "True" for r in batch)
                        progress(
                            f"noise {noise:g} mm, {rate:g} Hz, seed {seed}: "
                            f"{caught} / {len(batch)} caught"
                        )
                cells.append(StudyCell(float(noise), float(rate), rows))
    finally:
        if own:
            executor.shutdown(wait=False, cancel_futures=True)
    return cells


def study_table(cells: list[StudyCell], seeds) -> str:
    """Markdown: a row per (noise, rate)."""
    lines = [
        f"| noise (mm) | rate (Hz) | caught ({len(list(seeds))} seeds x the grid) | "
        f"not caught | prediction error {LEAD} s before the contact: p95 / median (mm) | "
        f"throws under 10 mm | last plan's catch point to the ball, max (mm) | "
        f"re-plans a throw |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for cell in cells:
        s = cell.summary()
        failed = ", ".join(f"{n} {v}" for v, n in s["not_caught"].items()) or "-"
        lines.append(
            f"| {s['noise_mm']:g} | {s['rate_hz']:g} | {s['caught']} / {s['throws']} | "
            f"{failed} | {s['lead_error_p95_mm']:.1f} / {s['lead_error_median_mm']:.1f} | "
            f"{100 * s['lead_error_under_10mm']:.0f} % | {s['last_plan_error_max_mm']:.1f} | "
            f"{s['replans_mean']:.1f} |"
        )
    return "\n".join(lines)


def seed_table(cell: StudyCell) -> str:
    """Markdown: a cell's catches by seed, and which throws were not caught."""
    lines = ["| seed | caught | not caught (test: verdict) |", "| --- | --- | --- |"]
    for seed in sorted({int(r["seed"]) for r in cell.rows}):
        rows = [r for r in cell.rows if int(r["seed"]) == seed]
        misses = (
            ", ".join(
                f"{r['test']}: {r.get('verdict') or 'error'}"
                for r in rows
                if r.get("caught") != "True"
            )
            or "-"
        )
        lines.append(
            f"| {seed} | {sum(r.get('caught') == 'True' for r in rows)} / {len(rows)} | {misses} |"
        )
    return "\n".join(lines)


__all__ = [
    "DEFAULT_SEEDS",
    "StudyCell",
    "TABLE_NOISES_MM",
    "TABLE_RATES_HZ",
    "cell_scenario",
    "check_cells",
    "run_study",
    "seed_table",
    "study_table",
]
