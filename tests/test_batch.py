"""The batch runner (catchbot/batch/), its report (catchbot/report.py) and `catchbot grid`.

Most throws here are cheap: a ball started 0.1 m in front of the catch plane and a scenario cut
to 0.05 s of simulated time (~0.5 s each, mostly building the diagram). One `grid` run is a real
thesis throw (~2.5 s) so that the exit status 0 of an all-caught grid is tested."""

import concurrent.futures
import csv
import json
import math
import shutil
import threading

import numpy as np
import pytest
from helpers import QUICK, run_cli
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from catchbot import batch
from catchbot.ballistics import plane_crossing
from catchbot.batch import (
    GRID_H,
    GRID_X,
    BatchThrow,
    grid_throws,
    read_results,
    region_grid,
    result_columns,
    run_batch,
    run_one,
    throws_from_file,
)
from catchbot.experiment import Throw
from catchbot.kinematics import JOINT_NAMES
from catchbot.metrics import VERDICTS
from catchbot.report import write_report
from catchbot.scenario import Scenario, load_scenario


def quick_throw(test, x=0.2, h=0.14):
    """A ball 0.1 m in front of the catch plane, flying straight at it at 3 m/s."""
    return BatchThrow(test, Throw([x, 0.45, h], [0.0, -3.0, 0.0]))


class UncheckedThrow(Throw):
    """A throw that passes the batch's check before the run (run_batch validates every throw
    and would record a NaN velocity as an invalid throw without simulating it): it stands for
    a throw whose simulation raises inside run_one."""

    def validate(self, scenario):
        pass


def bad_throw(test):
    """A throw whose simulation raises inside run_one (a NaN velocity, found only there)."""
    return BatchThrow(test, UncheckedThrow([0.2, 1.0, 0.1], [0.0, math.nan, 0.0]))


THROWS = [quick_throw(1), quick_throw(2, x=0.1, h=0.07), bad_throw(3)]


class CountingExecutor(concurrent.futures.Executor):
    """Any concurrent.futures.Executor: a one-thread pool that records what is submitted."""

    def __init__(self):
        self._pool = concurrent.futures.ThreadPoolExecutor(max_workers=1)
        self.tests = []
        self._lock = threading.Lock()

    def submit(self, fn, /, *args, **kwargs):
        with self._lock:
            self.tests.append(args[1].test)  # run_one(scenario_yaml, throw)
        return self._pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait=True, *, cancel_futures=False):
        self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)


def _rewrite_without(path, test):
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        fieldnames, rows = reader.fieldnames, [r for r in reader if r["test"] != str(test)]
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames)
        writer.writeheader()
        writer.writerows(rows)


@pytest.fixture(scope="module")
def quick_scenario():
    return load_scenario(overrides=QUICK)


@pytest.fixture(scope="module")
def batch_run(tmp_path_factory, quick_scenario):
    """Two quick throws and one that raises, on a custom Executor."""
    out = tmp_path_factory.mktemp("batch")
    executor = CountingExecutor()
    try:
        rows = run_batch(THROWS, quick_scenario, out, executor=executor, progress=False)
    finally:
        executor.shutdown()
    return out, rows, executor.tests


# ---------------------------------------------------------------------------------------------
# run_batch


def test_run_batch_on_any_executor_writes_one_row_per_throw(batch_run, quick_scenario):
    out, rows, submitted = batch_run
    assert sorted(submitted) == [1, 2, 3]
    assert [r["test"] for r in rows] == ["1", "2", "3"]
    assert rows == read_results(out / "results.csv")  # returned in test order, as written
    with (out / "results.csv").open(newline="") as f:
        assert next(csv.reader(f)) == result_columns()
    for r in rows[:2]:
        assert r["verdict"] in VERDICTS
        assert r["error"] == ""
        assert float(r["wall_time_s"]) > 0.0
        assert float(r["sim_time_s"]) == pytest.approx(0.05)
        # every measurement is a column: the flattened vectors included
        for key in (
            "max_position_error_mm",
            "mean_orientation_error_deg",
            "peak_torque_nm_5",
            "ball_final_position_m_2",
            "p_WBall0_1",
            "v_WBall0_1",
        ):
            assert r[key] != "", key
    assert rows[1]["p_WBall0_0"] == "0.1"
    # the scenario the batch ran is saved beside its results
    saved = yaml_load_typed(schema=Scenario, data=(out / "scenario.yaml").read_text())
    assert saved.min_duration_s == quick_scenario.min_duration_s == 0.05


def test_a_throw_that_raises_is_recorded_and_the_others_go_on(batch_run):
    _, rows, _ = batch_run
    error = rows[2]
    assert error["verdict"] == "error"
    assert error["caught"] == "False" and error["in_bin"] == "False"
    assert error["error"].startswith("BallFlightError:")
    assert "finite" in error["error"]
    assert "Traceback" in error["traceback"]
    assert error["v_WBall0_1"] == "nan"
    assert all(r["verdict"] != "error" for r in rows[:2])


def test_run_one_never_raises():
    row = run_one("{not: valid, yaml: [", quick_throw(9))
    assert row["test"] == 9 and row["verdict"] == "error" and row["caught"] is False
    assert row["error"]


def test_resume_runs_only_the_missing_throws(batch_run, quick_scenario, tmp_path):
    source, rows, _ = batch_run
    out = tmp_path / "resumed"
    shutil.copytree(source, out)
    _rewrite_without(out / "results.csv", 2)  # "interrupted" before test 2 finished
    executor = CountingExecutor()
    try:
        resumed = run_batch(
            THROWS, quick_scenario, out, executor=executor, resume=True, progress=False
        )
    finally:
        executor.shutdown()
    # test 2 was missing; test 3 had raised, and a resume tries it again
    assert sorted(executor.tests) == [2, 3]
    assert [r["test"] for r in resumed] == ["1", "2", "3"]
    assert resumed[0] == rows[0]  # not redone: the same wall_time_s cell and all
    assert resumed[2]["verdict"] == "error" and resumed[2]["error"] == rows[2]["error"]
    assert resumed[1]["verdict"] in VERDICTS
    assert resumed[1]["target_x"] == "" and resumed[1]["p_WBall0_0"] == "0.1"
    assert len(read_results(out / "results.csv")) == 3


def test_resume_with_nothing_left_runs_nothing(batch_run, quick_scenario, tmp_path):
    source, rows, _ = batch_run
    out = tmp_path / "done"
    shutil.copytree(source, out)
    _rewrite_without(out / "results.csv", 3)  # only the throws that finished without error
    before = (out / "results.csv").read_text()
    executor = CountingExecutor()
    try:
        again = run_batch(
            THROWS[:2], quick_scenario, out, executor=executor, resume=True, progress=False
        )
    finally:
        executor.shutdown()
    assert executor.tests == []
    assert again == rows[:2]
    assert (out / "results.csv").read_text() == before


def test_without_resume_a_batch_starts_over(batch_run, quick_scenario, tmp_path):
    source, _, _ = batch_run
    out = tmp_path / "again"
    shutil.copytree(source, out)
    executor = CountingExecutor()
    try:
        rows = run_batch([bad_throw(7)], quick_scenario, out, executor=executor, progress=False)
    finally:
        executor.shutdown()
    assert executor.tests == [7]
    assert [r["test"] for r in rows] == ["7"]
    assert [r["test"] for r in read_results(out / "results.csv")] == ["7"]


def test_run_one_is_deterministic():
    """The same throw twice gives the same numbers in every field but the wall time (a throw
    with an impact and a hold, so contact is in it)."""
    scenario = load_scenario(
        overrides="{min_duration_s: 0.3, settle_time_s: 0.05, plan: {hold_s: 0.05, "
        "drop_duration_s: 0.05}}"
    )
    scenario_yaml = yaml_dump_typed(scenario, schema=Scenario)
    throw = grid_throws()[14]
    first, second = run_one(scenario_yaml, throw), run_one(scenario_yaml, throw)
    assert first["error"] is None, first.get("traceback")
    assert first["impact_time_s"] is not None  # the ball did hit the hand
    assert first["wall_time_s"] > 0.0 and second["wall_time_s"] > 0.0
    first.pop("wall_time_s")
    second.pop("wall_time_s")
    assert set(first) == set(second)
    differ = [k for k in first if json.dumps(first[k]) != json.dumps(second[k])]
    assert differ == []


# ---------------------------------------------------------------------------------------------
# Which throws


def test_grid_throws_numbering_is_the_thesis_fig_6_21():
    throws = grid_throws()
    assert len(throws) == 30
    assert [t.test for t in throws] == list(range(1, 31))
    by_test = {t.test: t for t in throws}
    assert by_test[1].throw.target == [0.0, 0.0]
    assert by_test[15].throw.target == pytest.approx([0.2, 0.14])
    assert by_test[30].throw.target == pytest.approx([0.4, 0.35])
    for i, x in enumerate(GRID_X):
        for j, h in enumerate(GRID_H):
            t = by_test[6 * i + j + 1]
            assert t.throw.target == pytest.approx([x, h])
            crossing = plane_crossing(t.throw.p_WBall, t.throw.v_WBall)
            np.testing.assert_allclose(crossing.p_WBall, [x, 0.35, h], atol=1e-9)
            assert np.linalg.norm(t.throw.v_WBall) == pytest.approx(5.2)


def test_a_finer_grid_numbers_len_hs_i_plus_j_plus_1():
    xs, hs = region_grid((0.0, 0.4), (0.0, 0.35), 3, 4)
    np.testing.assert_allclose(xs, [0.0, 0.2, 0.4])
    np.testing.assert_allclose(hs, [0.0, 0.35 / 3, 0.7 / 3, 0.35])
    throws = grid_throws(xs, hs, speed=4.0, elevation_deg=30.0)
    assert [t.test for t in throws] == list(range(1, 13))
    assert throws[4 * 2 + 1].throw.target == pytest.approx([0.4, 0.35 / 3])
    np.testing.assert_allclose(
        throws[0].throw.v_WBall, [0.0, -4.0 * math.cos(math.radians(30)), 2.0]
    )
    with pytest.raises(ValueError, match="at least 1 x 1"):
        region_grid((0.0, 0.4), (0.0, 0.35), 0, 4)


def test_throws_from_csv(tmp_path):
    path = tmp_path / "throws.csv"
    path.write_text("test,x,h\n15,0.2,0.14\n,0.4,0.35\n")
    throws = throws_from_file(path, speed=5.2, elevation_deg=45.0)
    assert [t.test for t in throws] == [15, 2]  # no test number: the row number
    assert throws[0].throw.target == [0.2, 0.14]
    assert throws[0].throw.p_WBall == pytest.approx(grid_throws()[14].throw.p_WBall)
    assert throws[0].throw.v_WBall == pytest.approx(grid_throws()[14].throw.v_WBall)

    full = tmp_path / "full.csv"
    full.write_text("px,py,pz,vx,vy,vz\n0.1,2.0,0.3,0.0,-4.0,1.0\n")
    (item,) = throws_from_file(full)
    assert item.test == 1 and item.throw.target is None
    assert item.throw.p_WBall == [0.1, 2.0, 0.3] and item.throw.v_WBall == [0.0, -4.0, 1.0]


def test_throws_from_yaml_at_any_speed(tmp_path):
    path = tmp_path / "throws.yaml"
    path.write_text(
        "throws:\n"
        "  - {test: 4, x: 0.1, h: 0.21}\n"
        "  - {px: 0.0, py: 3.0, pz: 0.1, vx: 0.0, vy: -5.0, vz: 2.0}\n"
    )
    throws = throws_from_file(path, speed=4.0, elevation_deg=30.0)
    assert [t.test for t in throws] == [4, 2]
    np.testing.assert_allclose(
        throws[0].throw.v_WBall, [0.0, -4.0 * math.cos(math.radians(30)), 2.0]
    )
    first = throws[0].throw
    np.testing.assert_allclose(
        plane_crossing(first.p_WBall, first.v_WBall).p_WBall, [0.1, 0.35, 0.21], atol=1e-9
    )
    assert throws[1].throw.v_WBall == [0.0, -5.0, 2.0]

    plain = tmp_path / "plain.yml"
    plain.write_text("- {x: 0.3, h: 0.0}\n")
    assert throws_from_file(plain)[0].throw.target == [0.3, 0.0]


@pytest.mark.parametrize(
    "name, text, match",
    [
        ("missing.csv", "test,px,py,pz,vx,vy\n1,0,2,0,0,-4\n", "row 1"),
        ("word.csv", "x,h\n0.1,0.2\n0.1,high\n", "row 2"),
        ("nan.csv", "x,h\n0.1,0.2\n0.1,0.2\nnan,0.1\n", "row 3"),
        ("missing.yaml", "- {x: 0.1, h: 0.2}\n- {x: 0.1}\n", "row 2"),
        ("empty.csv", "x,h\n", "no throws"),
        ("empty.yaml", "{}\n", "no throws"),
        ("throws.txt", "x,h\n0.1,0.2\n", ".csv or .yaml"),
    ],
)
def test_a_bad_throws_file_is_a_value_error_with_the_row(tmp_path, name, text, match):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        throws_from_file(path)


def test_a_yaml_item_that_is_not_a_mapping_is_a_value_error(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- {x: 0.1, h: 0.2}\n- [0.1, 0.2]\n")
    with pytest.raises(ValueError, match="row 2"):
        throws_from_file(path)


def test_a_csv_may_mix_targets_and_full_states(tmp_path):
    path = tmp_path / "mixed.csv"
    path.write_text("test,x,h,px,py,pz,vx,vy,vz\n1,0.2,0.14,,,,,,\n2,,,0.1,2.0,0.3,0.0,-4.0,1.0\n")
    throws = throws_from_file(path)
    assert throws[0].throw.target == [0.2, 0.14]
    assert throws[1].throw.p_WBall == [0.1, 2.0, 0.3]


# ---------------------------------------------------------------------------------------------
# The report


def test_write_report_summary_table_and_figures(batch_run, quick_scenario, tmp_path):
    _, rows, _ = batch_run
    summary = write_report(rows, tmp_path, quick_scenario, wall_time_s=12.5, workers=1)
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk["throws"] == summary["throws"] == 3
    assert on_disk["caught"] == sum(r["caught"] == "True" for r in rows)
    assert sum(on_disk["verdicts"].values()) == 3 and on_disk["verdicts"]["error"] == 1
    assert on_disk["errors"] == [{"test": "3", "error": rows[2]["error"]}]
    assert on_disk["total_wall_time_s"] == 12.5 and on_disk["workers"] == 1
    assert on_disk["scenario"] == {
        "contact": "point",
        "ik": "robust",
        "time_step_s": 0.0,
        "accuracy": 1e-5,
    }
    # the error row is left out of the measurements, the others are in
    expected = max(float(r["max_position_error_mm"]) for r in rows[:2])
    assert on_disk["max_position_error_mm"] == pytest.approx(expected)
    assert list(on_disk["max_peak_torque_nm"]) == list(JOINT_NAMES)
    assert on_disk["max_peak_torque_nm"]["shoulder_1"] == pytest.approx(
        max(float(r["peak_torque_nm_0"]) for r in rows[:2])
    )

    report = (tmp_path / "report.md").read_text()
    table = summary["table_markdown"]
    assert table in report
    assert table.startswith("| measure | thesis (section 6.3) | catchbot |")
    assert "| max position error before the catch | 8.4 mm |" in table
    assert f"| catch rate | 30 / 30 caught, dropped in the bin | {on_disk['caught']} / 3 " in table
    assert "## Errors" in report and "- test 3: BallFlightError" in report
    for name in (
        "position_error_per_test",
        "orientation_error_per_test",
        "peak_torques",
        "verdict_map",
    ):
        png = tmp_path / f"{name}.png"
        assert f"![{name}]({name}.png)" in report
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_write_report_of_nothing_and_without_figures(tmp_path):
    summary = write_report([], tmp_path, load_scenario(), figures=False)
    assert summary["throws"] == 0 and summary["caught"] == 0
    assert (tmp_path / "report.md").exists() and (tmp_path / "summary.json").exists()
    assert not list(tmp_path.glob("*.png"))


# ---------------------------------------------------------------------------------------------
# `catchbot grid`


def test_grid_command_end_to_end_and_resume(tmp_path, capsys):
    """A real caught throw in a process pool (exit 0), then --resume with the same throw and a
    second one that can never reach the catch plane: the caught one is not redone, the other
    is recorded as an invalid throw, exit 1."""
    out = tmp_path / "grid"
    first = tmp_path / "first.csv"
    first.write_text("test,x,h\n15,0.2,0.14\n")
    assert run_cli(["grid", "--throws", str(first), "--out", str(out), "--workers", "1"]) == 0
    captured = capsys.readouterr()
    assert "| measure | thesis (section 6.3) | catchbot |" in captured.out
    assert "Traceback" not in captured.err
    (row,) = read_results(out / "results.csv")
    assert row["test"] == "15" and row["verdict"] == "caught" and row["caught"] == "True"
    assert (row["target_x"], row["target_h"]) == ("0.2", "0.14")
    for name in (
        "summary.json",
        "report.md",
        "scenario.yaml",
        "position_error_per_test.png",
        "orientation_error_per_test.png",
        "peak_torques.png",
        "verdict_map.png",
    ):
        assert (out / name).stat().st_size > 0, name
    assert json.loads((out / "summary.json").read_text())["caught"] == 1

    both = tmp_path / "both.csv"
    # (a resume refuses another throw under test 15: it is the same one, as x, h)
    both.write_text("test,x,h,px,py,pz,vx,vy,vz\n15,0.2,0.14,,,,,,\n16,,,0.2,1.0,0.1,0.0,1.0,0.0\n")
    assert (
        run_cli(
            [
                "grid",
                "--throws",
                str(both),
                "--out",
                str(out),
                "--workers",
                "1",
                "--resume",
                "--no-figures",
            ]
        )
        == 1
    )
    captured = capsys.readouterr()
    rows = read_results(out / "results.csv")
    assert [r["test"] for r in rows] == ["15", "16"]
    assert rows[0] == row  # test 15 is finished: not redone (same wall_time_s)
    assert rows[1]["verdict"] == "invalid_throw" and "moves away" in rows[1]["note"]
    assert rows[1]["error"] == "" and rows[1]["wall_time_s"] == ""  # not simulated
    assert "test 16: invalid throw: the ball moves away" in captured.err
    assert "Traceback" not in captured.err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["throws"] == 2 and summary["caught"] == 1


@pytest.fixture
def fake_run_batch(monkeypatch):
    """`catchbot grid` without simulating: records the throws and options it would run."""
    calls = []

    def fake(
        throws,
        scenario,
        out_dir,
        executor=None,
        workers=None,
        resume=False,
        progress=True,
        stats=None,
        overwrite=True,
    ):
        calls.append({"throws": throws, "scenario": scenario, "workers": workers, "resume": resume})
        return []

    monkeypatch.setattr(batch, "run_batch", fake)
    return calls


def test_grid_default_is_the_thesis_grid(fake_run_batch, tmp_path, capsys):
    assert (
        run_cli(
            [
                "grid",
                "--out",
                str(tmp_path),
                "--workers",
                "2",
                "--resume",
                "--contact",
                "hydroelastic",
                "--no-figures",
            ]
        )
        == 1
    )  # nothing was caught
    (call,) = fake_run_batch
    assert [t.test for t in call["throws"]] == list(range(1, 31))
    assert call["throws"][14].throw.target == pytest.approx([0.2, 0.14])
    assert call["workers"] == 2 and call["resume"] is True
    assert call["scenario"].contact.model == "hydroelastic"


def test_grid_finer_grid_options(fake_run_batch, tmp_path):
    run_cli(
        [
            "grid",
            "--out",
            str(tmp_path),
            "--nx",
            "3",
            "--nh",
            "2",
            "--x-range",
            "0",
            "0.2",
            "--h-range",
            "0.1",
            "0.3",
            "--speed",
            "4",
            "--elevation",
            "30",
            "--no-figures",
        ]
    )
    (call,) = fake_run_batch
    throws = call["throws"]
    assert [t.test for t in throws] == [1, 2, 3, 4, 5, 6]
    np.testing.assert_allclose(
        [t.throw.target for t in throws],
        [[0.0, 0.1], [0.0, 0.3], [0.1, 0.1], [0.1, 0.3], [0.2, 0.1], [0.2, 0.3]],
    )
    np.testing.assert_allclose(
        throws[0].throw.v_WBall, [0.0, -4.0 * math.cos(math.radians(30)), 2.0]
    )
    # only one of --nx/--nh: the thesis's count for the other
    fake_run_batch.clear()
    run_cli(["grid", "--out", str(tmp_path), "--nx", "2", "--no-figures"])
    assert len(fake_run_batch[0]["throws"]) == 2 * len(GRID_H)


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--workers", "0"], "--workers"),
        (["--nx", "-1"], "at least 1 x 1"),
        (["--throws", "NOFILE.csv"], "NOFILE.csv"),
        (["--set", "{plan: {bogus: 1}}"], "bogus"),
        (["--scenario", "Nope"], "Nope"),
        (["--speed", "-1"], "speed"),
    ],
)
def test_grid_usage_errors(fake_run_batch, tmp_path, capsys, argv, words):
    assert run_cli(["grid", "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err
    assert words in err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    assert fake_run_batch == []


def test_grid_bad_throws_file_names_the_row(fake_run_batch, tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("x,h\n0.1,0.2\n0.1,\n")
    assert run_cli(["grid", "--out", str(tmp_path), "--throws", str(path)]) == 2
    err = capsys.readouterr().err
    assert "row 2" in err and len(err.strip().splitlines()) == 1
    assert fake_run_batch == []


def test_grid_nx_zero_is_a_usage_error(fake_run_batch, tmp_path, capsys):
    assert run_cli(["grid", "--out", str(tmp_path), "--nx", "0", "--no-figures"]) == 2
    assert fake_run_batch == []
