"""catchbot camera-study: the grid seen by a camera over seeds, noise levels and rates (a
throw of it here), its table, and the command's refusals."""

import json

import pytest

from catchbot.batch import grid_throws
from catchbot.camera_study import StudyCell, cell_scenario, run_study, seed_table, study_table
from catchbot.scenario import load_scenario


def test_a_cell_is_the_scenario_with_that_camera_and_seed():
    base = load_scenario("Camera")
    s = cell_scenario(base, 2.0, 200.0, 7)
    assert (s.sensing.mode, s.sensing.noise_m, s.sensing.rate_hz, s.random_seed) == (
        "camera",
        0.002,
        200.0,
        7,
    )
    assert base.sensing.noise_m == 0.005 and base.random_seed == 0  # not changed
    with pytest.raises(ValueError, match="rate_hz"):
        cell_scenario(base, 5.0, 5000.0, 0)


def test_a_study_of_one_throw_over_two_seeds(tmp_path):
    centre = [t for t in grid_throws() if t.test == 15]
    # The study's machinery, on the discrete plant (a camera catch costs 3x under CENIC).
    cells = run_study(
        load_scenario("Camera", overrides="{plant: {time_step: 0.001}}"),
        tmp_path,
        seeds=[0, 1],
        throws=centre,
    )
    assert len(cells) == 1
    cell = cells[0]
    assert (cell.noise_mm, cell.rate_hz) == (5.0, 100.0) and len(cell.rows) == 2
    assert cell.caught() == 2
    # Two seeds, two draws of the noise: the filter's errors differ.
    a, b = (row["prediction_error_by_lead_mm_0.3"] for row in cell.rows)
    assert a != b
    summary = cell.summary()
    assert summary["caught"] == 2 and summary["throws"] == 2
    assert 0.0 < summary["lead_error_median_mm"] < 20.0
    assert "| 5 | 100 | 2 / 2 |" in study_table(cells, [0, 1])
    assert "| 0 | 1 / 1 | - |" in seed_table(cell)
    assert (tmp_path / "noise5mm_100Hz" / "seed1" / "results.csv").exists()


def test_a_cell_reports_what_was_not_caught():
    rows = [
        {"seed": "0", "test": "1", "caught": "True", "verdict": "caught"},
        {"seed": "0", "test": "2", "caught": "False", "verdict": "dropped"},
        {"seed": "1", "test": "1", "caught": "False", "verdict": "dropped"},
    ]
    cell = StudyCell(5.0, 100.0, rows)
    assert cell.summary()["not_caught"] == {"dropped": 2}
    assert "2: dropped" in seed_table(cell) and "1 dropped" not in seed_table(cell)
    json.dumps(cell.summary())  # a summary is JSON (NaN for the missing errors)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--seeds", "0", "0"], "repeats a seed"),
        (["--noises-mm", "-1"], "--noises-mm must be in"),
        (["--rates-hz", "0"], "--rates-hz must be in"),
    ],
)
def test_the_command_refuses_bad_values_before_running(argv, message, capsys, tmp_path):
    from catchbot.cli import main

    assert main(["camera-study", "--out", str(tmp_path), *argv]) == 2
    assert message in capsys.readouterr().err
