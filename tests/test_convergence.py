"""The convergence study (catchbot/convergence.py, `catchbot convergence`): every verdict at each
step and contact model, the changes against the finest step, and its own verdict on them.

Cheap throws (a ball 0.1 m in front of the catch plane, 0.05 s simulated) for the machinery; the
real study of the default scenario is on docs/convergence.md (`catchbot convergence`)."""

import concurrent.futures
import json

import pytest
from helpers import QUICK

from catchbot.batch import BatchThrow
from catchbot.cli import main
from catchbot.convergence import Study, run_study
from catchbot.experiment import Throw
from catchbot.scenario import load_scenario


def quick_throws():
    return [
        BatchThrow(1, Throw([0.2, 0.45, 0.14], [0.0, -3.0, 0.0])),
        BatchThrow(2, Throw([0.1, 0.45, 0.07], [0.0, -3.0, 0.0])),
    ]


def test_a_study_runs_every_step_and_model_and_compares_against_the_finest(tmp_path):
    scenario = load_scenario("Discrete", overrides=QUICK)
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as executor:
        study = run_study(
            scenario, quick_throws(), tmp_path, models=("point", "hydroelastic"), executor=executor
        )
    assert study.steps == pytest.approx([1e-3, 5e-4, 2.5e-4])
    assert set(study.rows) == {(m, h) for m in ("point", "hydroelastic") for h in study.steps}
    for (model, h), rows in study.rows.items():
        assert sorted(rows) == [1, 2]
        assert all(float(r["time_step_s"]) == pytest.approx(h) for r in rows.values())
        assert all(r["contact_model"] == model for r in rows.values())
    # Each batch in its own folder; the table and the summary written beside them.
    assert (tmp_path / "point_250us" / "results.csv").exists()
    summary = json.loads((tmp_path / "convergence.json").read_text())
    assert summary["converged"] == study.converged()
    assert summary["outcome_converged"] == study.outcome_converged()
    assert "| 1 |" in (tmp_path / "convergence.md").read_text()


def _study(verdicts_fine, error_coarse):
    row = {
        "target_x": "0.2",
        "target_h": "0.14",
        "verdict": "caught",
        "max_position_error_mm": "6.0",
        "mean_position_error_mm": "2.0",
    }
    coarse = dict(row, max_position_error_mm=str(error_coarse))
    fine = dict(row, verdict=verdicts_fine)
    return Study(
        [1e-3, 5e-4], ["point"], {("point", 1e-3): {15: coarse}, ("point", 5e-4): {15: fine}}
    )


def test_the_study_judges_verdicts_and_errors():
    assert _study("caught", 6.2).converged()  # 3 % apart
    assert not _study("caught", 6.5).converged()  # 8 % apart
    study = _study("dropped", 6.0)
    assert not study.converged() and not study.outcome_converged()
    assert "**differ**" in study.table()
    kind = _study("dropped", 6.0)  # a drop that becomes a miss: not converged, still not caught
    kind.rows[("point", 1e-3)][15]["verdict"] = "missed"
    assert not kind.converged() and kind.outcome_converged()
    assert _study("caught", 6.2).outcome_converged()
    assert study.relative_change("point", 15, "max_position_error_mm", 1e-3) == 0.0


def test_the_command_refuses_a_step_whose_quarter_is_too_fine(capsys):
    assert main(["convergence", "--time-step", "2e-5"]) == 2
    assert "quarter" in capsys.readouterr().err


def test_a_run_that_raised_is_never_converged():
    study = _study("caught", 6.0)
    study.rows[("point", 5e-4)][15] = {
        "target_x": "0.2",
        "target_h": "0.14",
        "verdict": "error",
        "max_position_error_mm": "",
        "mean_position_error_mm": "",
    }
    assert not study.converged()
    assert "nan" in study.table()


@pytest.mark.slow
def test_the_defaults_verdicts_do_not_change_when_the_step_is_halved(tmp_path):
    """The issue's criterion: the grid's centre and four corners, both contact models, the same
    verdict at the default step and half of it. The default plant is continuous, so "half the
    step" is a quarter of CENIC's accuracy (its error grows with the square of its step: the
    study's own refinement). About 4 minutes on two cores."""
    from catchbot.batch import grid_throws
    from catchbot.convergence import CENTRE_AND_CORNERS

    throws = [t for t in grid_throws() if t.test in CENTRE_AND_CORNERS]
    study = run_study(load_scenario(), throws, tmp_path, divisions=(1, 2))
    assert study.parameter == "accuracy" and study.steps == pytest.approx([1e-5, 2.5e-6])
    for model in study.models:
        for test in study.tests():
            assert study.verdicts(model, test) == ["caught", "caught"], (model, test)


def test_the_command_takes_its_throws_from_a_file_and_refuses_a_bad_name(tmp_path, capsys):
    """A map's throws (test, px..vz) as grid's --throws reads them; a name that is neither a
    study's nor a throws file is a usage error, not a traceback."""
    throws = tmp_path / "throws.csv"
    throws.write_text("test,px,py,pz,vx,vy,vz\n7,0.2,0.45,0.14,0.0,-3.0,0.0\n")
    out = tmp_path / "study"
    assert main(
        [
            "convergence",
            "--scenario",
            "Discrete",
            "--contact",
            "point",
            "--set",
            QUICK,
            "--throws",
            str(throws),
            "--out",
            str(out),
            "--workers",
            "1",
        ]
    ) in (0, 1)
    summary = json.loads((out / "convergence.json").read_text())
    assert summary["tests"] == [7] and summary["models"] == ["point"]
    capsys.readouterr()
    assert main(["convergence", "--throws", "gird"]) == 2
    assert "centre-corners, grid or a throws file" in capsys.readouterr().err
    assert main(["convergence", "--throws", str(tmp_path / "missing.csv")]) == 2
    assert "missing.csv" in capsys.readouterr().err


def test_a_change_within_the_floor_counts_as_converged():
    """The criterion: a change within 5 % or 0.1 mm, whichever is larger. A 0.5 mm mean that
    moves 0.08 mm (16 %) is converged; the same 16 % of a 5 mm mean (0.8 mm) is not."""
    from catchbot.convergence import Study

    def rows(mean_a, mean_b):
        row = {"target_x": "0.2", "target_h": "0.14", "verdict": "caught"}
        a = {**row, "max_position_error_mm": "6.0", "mean_position_error_mm": str(mean_a)}
        b = {**row, "max_position_error_mm": "6.0", "mean_position_error_mm": str(mean_b)}
        return {("point", 1e-5): {15: a}, ("point", 2.5e-6): {15: b}}

    small = Study([1e-5, 2.5e-6], ["point"], rows(0.58, 0.50), parameter="accuracy")
    large = Study([1e-5, 2.5e-6], ["point"], rows(5.8, 5.0), parameter="accuracy")
    assert small.converged() and not large.converged()


def test_a_throw_backs_landing_error_is_compared_across_the_steps():
    study = _study("thrown", 6.2)
    assert not study.has_throws()
    study.rows[("point", 1e-3)][15]["throw_error_m"] = "0.12"
    study.rows[("point", 5e-4)][15]["throw_error_m"] = "0.1"
    assert study.has_throws()
    assert "| 15 | point | 12.0 / 10.0 | 2.0 |" in study.throw_table()
    assert study.outcome_converged()  # thrown at both steps
    study.rows[("point", 5e-4)][15]["verdict"] = "throw_missed"
    assert not study.outcome_converged()
