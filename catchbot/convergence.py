"""Does a verdict depend on the solver? The same throws at a time step, half of it and a quarter
of it, with each contact model: every verdict side by side and the change of every measurement
against the finest step.

Each (contact model, step) is one batch (catchbot.batch.run_batch) in its own folder, so a study
is resumable like a grid. A study converges when, for every contact model, the verdicts at every
step equal those at the finest and the tracking errors are within `tolerance` of the finest
step's (5 %: the issue's criterion for the default step)."""

import copy
import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from catchbot.batch import check_fresh, run_batch
from catchbot.kinematics import JOINT_NAMES
from catchbot.measurement import PHASES
from catchbot.metrics import finite_or_none

#: The measurements compared across steps (per throw): name in a results row -> unit.
MEASURES = {
    "max_position_error_mm": "mm",
    "mean_position_error_mm": "mm",
    "max_orientation_error_deg": "deg",
    "mean_orientation_error_deg": "deg",
}
#: The verdicts that count as a success: a catch, and a throw back that lands (Scenario.throw).
SUCCESSES = ("caught", "thrown")
#: The thesis grid's centre and four corners (its test numbers, Fig. 6.21).
CENTRE_AND_CORNERS = (15, 1, 6, 25, 30)


@dataclasses.dataclass
class Study:
    """The rows of each (model, step) batch, keyed by test number."""

    steps: list[float]  # s, the discrete plant's steps; or CENIC's accuracies
    models: list[str]
    rows: dict[tuple[str, float], dict[int, dict]]
    tolerance: float = 0.05
    # mm: a change this small counts as converged whatever its share (the criterion: 5 % or
    # 0.1 mm, whichever is larger; a sub-millimetre mean moves by more than 5 % on round-off).
    floor_mm: float = 0.1
    parameter: str = "step"  # or "accuracy"

    def _labels(self) -> str:
        """'1 / 0.5 / 0.25 ms' or 'accuracy 1e-05 / 2.5e-06 / 6.25e-07'."""
        if self.parameter == "accuracy":
            return "accuracy " + " / ".join(f"{a:g}" for a in self.steps)
        return " / ".join(f"{1e3 * h:g}" for h in self.steps) + " ms"

    def _label(self, h: float) -> str:
        return f"accuracy {h:g}" if self.parameter == "accuracy" else f"{1e3 * h:g} ms"

    def verdicts(self, model: str, test: int) -> list[str]:
        return [self.rows[(model, h)][test]["verdict"] for h in self.steps]

    def value(self, model: str, h: float, test: int, measure: str) -> float:
        """A measurement of one run; NaN where the run has none (an error row)."""
        text = self.rows[(model, h)][test].get(measure)
        return float(text) if text not in (None, "") else math.nan

    def relative_change(self, model: str, test: int, measure: str, h: float) -> float:
        """(value at h - value at the finest step) / value at the finest step."""
        finest = self.value(model, self.steps[-1], test, measure)
        value = self.value(model, h, test, measure)
        return (value - finest) / finest if finest else (0.0 if value == finest else math.inf)

    def converged(self) -> bool:
        for model in self.models:
            for test in self.tests():
                if len(set(self.verdicts(model, test))) != 1:
                    return False
                for measure in ("max_position_error_mm", "mean_position_error_mm"):
                    if any(not self._within(model, test, measure, h) for h in self.steps):
                        return False
        return True

    def _within(self, model: str, test: int, measure: str, h: float) -> bool:
        """A measure (mm) at h within tolerance of the finest step's, or within floor_mm of it
        (NaN fails)."""
        change = self.value(model, h, test, measure) - self.value(
            model, self.steps[-1], test, measure
        )
        relative = self.relative_change(model, test, measure, h)
        return abs(relative) <= self.tolerance or abs(change) <= self.floor_mm

    def outcome_converged(self) -> bool:
        """Whether, for every model, each throw is caught at every step or at none: what a map
        counts, whatever the kind of a failure (a miss that becomes a drop keeps it)."""
        return all(
            len({v in SUCCESSES for v in self.verdicts(model, test)}) == 1
            for model in self.models
            for test in self.tests()
        )

    def tests(self) -> list[int]:
        return sorted(next(iter(self.rows.values())))

    def table(self) -> str:
        """Markdown: a row per throw and model, the verdict at each step and the largest change
        of the tracking errors against the finest step."""
        lines = [
            f"| test | target (x, h) m | contact | verdict at {self._labels()} | max position "
            f"error (mm) | its change | mean position error change |",
            "| --- | --- | --- | --- | --- | --- | --- |",
        ]
        for test in self.tests():
            for model in self.models:
                first = self.rows[(model, self.steps[0])][test]
                target = (
                    f"({float(first['target_x']):g}, {float(first['target_h']):g})"
                    if first.get("target_x") not in (None, "")
                    else "-"
                )
                verdicts = self.verdicts(model, test)
                errors = " / ".join(
                    f"{self.value(model, h, test, 'max_position_error_mm'):.2f}" for h in self.steps
                )
                change = max(
                    abs(self.relative_change(model, test, "max_position_error_mm", h))
                    for h in self.steps
                )
                mean_change = max(
                    abs(self.relative_change(model, test, "mean_position_error_mm", h))
                    for h in self.steps
                )
                same = "" if len(set(verdicts)) == 1 else " **differ**"
                lines.append(
                    f"| {test} | {target} | {model} | {' / '.join(verdicts)}{same} | "
                    f"{errors} | {100 * change:.1f} % | {100 * mean_change:.1f} % |"
                )
        return "\n".join(lines)

    def torque_table(self, floor_nm: float = 1.0) -> str:
        """Markdown: per contact model and phase of the catch, the largest peak torque over the
        throws and joints at each step, and the largest change of a joint's peak against the
        finest step (over the throws; peaks under floor_nm are left out of the change)."""
        lines = [
            f"| contact | phase | largest peak (N m) at {self._labels()} | largest change "
            "of a joint's peak | where |",
            "| --- | --- | --- | --- | --- |",
        ]
        for model in self.models:
            for phase in PHASES:

                def peaks(h, test, model=model, phase=phase):
                    row = self.rows[(model, h)][test]
                    return np.array(
                        [
                            float(row.get(f"peak_torque_{phase}_nm_{k}") or "nan")
                            for k in range(len(JOINT_NAMES))
                        ]
                    )

                largest = [
                    float(np.nanmax([peaks(h, t) for t in self.tests()]))
                    if np.isfinite([peaks(h, t) for t in self.tests()]).any()
                    else math.nan
                    for h in self.steps
                ]
                worst, where = 0.0, "-"
                for test in self.tests():
                    fine = peaks(self.steps[-1], test)
                    for h in self.steps[:-1]:
                        change = np.abs(peaks(h, test) - fine) / np.where(
                            fine > floor_nm, fine, np.nan
                        )
                        if np.isfinite(change).any() and np.nanmax(change) > worst:
                            k = int(np.nanargmax(change))
                            worst = float(change[k])
                            where = f"test {test}, {JOINT_NAMES[k]}, {self._label(h)}"
                lines.append(
                    f"| {model} | {phase} | {' / '.join(f'{x:.1f}' for x in largest)}"
                    f" | {100 * worst:.0f} % | {where} |"
                )
        return "\n".join(lines)

    def has_throws(self) -> bool:
        """Whether the runs threw the ball back (their rows have a throw's landing error)."""
        return any(
            r.get("throw_error_m") not in (None, "")
            for rows in self.rows.values()
            for r in rows.values()
        )

    def throw_table(self) -> str:
        """Markdown: a row per throw and model, the throw back's landing error (cm) at each step
        and its largest change against the finest step's (cm)."""
        lines = [
            f"| test | contact | landing error at {self._labels()} (cm) | its change (cm) |",
            "| --- | --- | --- | --- |",
        ]
        for test in self.tests():
            for model in self.models:
                errors = [self.value(model, h, test, "throw_error_m") for h in self.steps]
                change = max(abs(e - errors[-1]) for e in errors)
                lines.append(
                    f"| {test} | {model} | {' / '.join(f'{100 * e:.1f}' for e in errors)} | "
                    f"{100 * change:.1f} |"
                )
        return "\n".join(lines)

    def summary(self) -> dict:
        return {
            ("accuracies" if self.parameter == "accuracy" else "steps_s"): self.steps,
            "models": self.models,
            "tests": self.tests(),
            "tolerance": self.tolerance,
            "converged": self.converged(),
            "outcome_converged": self.outcome_converged(),
            "verdicts": {
                model: {str(t): self.verdicts(model, t) for t in self.tests()}
                for model in self.models
            },
        }


def run_study(
    scenario,
    throws,
    out_dir: Path,
    models=("point", "hydroelastic"),
    divisions=(1, 2, 4),
    workers: int | None = None,
    resume: bool = False,
    executor=None,
    overwrite: bool = True,
) -> Study:
    """Run `throws` at the scenario's step divided by each of `divisions`, for each model (for
    a continuous plant: its accuracy divided by the divisions' squares). Without resume and
    overwrite, a BatchError for a folder that holds a batch already, before anything runs."""
    out_dir = Path(out_dir)
    continuous = scenario.continuous
    steps = (
        [scenario.simulator_config.accuracy / d**2 for d in divisions]
        if continuous
        else [scenario.plant.time_step / d for d in divisions]
    )
    variants = []
    for model in models:
        for h in steps:
            variant = copy.deepcopy(scenario)
            variant.contact.model = model
            if continuous:
                variant.simulator_config.accuracy = h
            else:
                variant.plant.time_step = h
            variant.validate()
            folder = out_dir / (
                f"{model}_accuracy{h:g}" if continuous else f"{model}_{h * 1e6:g}us"
            )
            if not (resume or overwrite):
                check_fresh(folder)  # every folder before the first batch runs
            variants.append((model, h, variant, folder))
    rows = {}
    for model, h, variant, folder in variants:
        batch = run_batch(
            throws,
            variant,
            folder,
            executor=executor,
            workers=workers,
            resume=resume,
            progress=False,
            overwrite=overwrite,
        )
        rows[(model, h)] = {int(r["test"]): r for r in batch}
    study = Study(steps, list(models), rows, parameter="accuracy" if continuous else "step")
    throws = "\n\n" + study.throw_table() if study.has_throws() else ""
    (out_dir / "convergence.md").write_text(
        study.table() + "\n\n" + study.torque_table() + throws + "\n"
    )
    (out_dir / "convergence.json").write_text(
        json.dumps(finite_or_none(study.summary()), indent=2, allow_nan=False) + "\n"
    )
    return study
