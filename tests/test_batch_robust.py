"""The batch runner when things go wrong: a resume with other settings, a results file torn by a
kill or with stray lines, a killed parent, bad throws files and output folders, throws that can
never be caught, numbers that JSON cannot hold.

Most tests run `catchbot grid` for real but for the simulation (`fake_sim`: run_one is a
stand-in on a thread pool), so they take milliseconds; the one that kills a real `catchbot
grid` process runs cheap throws (see tests/test_batch.py) in a real worker."""

import concurrent.futures
import csv
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from batch_fakes import fake_row
from helpers import QUICK, run_cli

from catchbot.batch import (
    BatchError,
    BatchThrow,
    read_results,
    run_batch,
    runner,
    store,
    throws_from_file,
)
from catchbot.experiment import Throw
from catchbot.report import write_report
from catchbot.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
#: Three targets (the thesis's throw at --speed, --elevation): tests 1, 2, 3.
TARGETS = "test,x,h\n1,0.0,0.0\n2,0.2,0.14\n3,0.4,0.35\n"


@pytest.fixture
def fake_sim(monkeypatch):
    """`catchbot grid` without simulating; returns the test numbers run_one was called for."""
    ran = []

    def fake_run_one(scenario_yaml, item):
        ran.append(item.test)
        return fake_row(scenario_yaml, item)

    monkeypatch.setattr(runner, "run_one", fake_run_one)
    monkeypatch.setattr(
        runner, "default_executor", lambda workers=None: concurrent.futures.ThreadPoolExecutor(1)
    )
    return ran


def grid(tmp_path, *argv, throws=TARGETS):
    """`catchbot grid` on a throws file (TARGETS by default) into tmp_path/out."""
    path = tmp_path / "throws.csv"
    path.write_text(throws)
    return run_cli(
        ["grid", "--throws", str(path), "--out", str(tmp_path / "out"), "--no-figures", *argv]
    )


def one_line(err: str) -> str:
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


def files(out: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(out.iterdir()) if p.is_file()}


def data_lines(out: Path) -> list[str]:
    """results.csv's rows as written (each a single line here: no traceback in them)."""
    with (out / "results.csv").open(newline="") as f:
        return f.read().split("\r\n")[1:-1]


# ---------------------------------------------------------------------------------------------
# 1. A resume does not mix results made with other settings.


def test_resume_refuses_another_speed(fake_sim, tmp_path, capsys):
    assert grid(tmp_path) == 0
    before = files(tmp_path / "out")
    capsys.readouterr()
    fake_sim.clear()
    assert grid(tmp_path, "--resume", "--speed", "6.0") == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith("catchbot grid: error: cannot resume in ")
    assert "the throws differ" in line and "test 1, 2, 3 has another initial state" in line
    assert fake_sim == []
    assert files(tmp_path / "out") == before  # results, scenario.yaml, throws.yaml untouched


def test_resume_refuses_another_scenario_naming_the_fields(fake_sim, tmp_path, capsys):
    assert grid(tmp_path) == 0
    before = files(tmp_path / "out")
    capsys.readouterr()
    fake_sim.clear()
    assert grid(tmp_path, "--resume", "--time-step", "0.0005", "--contact", "hydroelastic") == 2
    line = one_line(capsys.readouterr().err)
    assert "the scenario differs" in line
    assert "contact.model point -> hydroelastic" in line
    assert "plant.time_step 0.0 -> 0.0005" in line
    assert "throws differ" not in line
    assert fake_sim == []
    assert files(tmp_path / "out") == before
    # both at once: both are said
    assert grid(tmp_path, "--resume", "--time-step", "0.0005", "--speed", "6.0") == 2
    line = one_line(capsys.readouterr().err)
    assert "plant.time_step 0.0 -> 0.0005" in line and "the throws differ" in line


def test_resume_with_the_same_settings_runs_the_rest_and_may_add_throws(fake_sim, tmp_path):
    assert grid(tmp_path, "--speed", "6.0") == 0
    out = tmp_path / "out"
    first, second, third = data_lines(out)
    (out / "results.csv").write_bytes(
        (out / "results.csv").read_bytes().replace((second + "\r\n").encode(), b"")
    )  # interrupted before test 2 finished
    fake_sim.clear()
    assert grid(tmp_path, "--resume", "--speed", "6.0", throws=TARGETS + "4,0.3,0.21\n") == 0
    assert fake_sim == [2, 4]
    lines = data_lines(out)
    assert lines[:2] == [first, third]  # kept byte for byte
    assert [r["test"] for r in read_results(out / "results.csv")] == ["1", "3", "2", "4"]
    assert "test: 4" in (out / "throws.yaml").read_text()


def test_a_fresh_run_rewrites_the_record(fake_sim, tmp_path):
    assert grid(tmp_path) == 0
    out = tmp_path / "out"
    before = files(out)
    assert grid(tmp_path, "--speed", "6.0", "--time-step", "0.0005", "--overwrite") == 0
    after = files(out)
    for name in ("results.csv", "scenario.yaml", "throws.yaml"):
        assert after[name] != before[name], name
    assert "time_step: 0.0005" in after["scenario.yaml"].decode()
    # and a resume with these settings is accepted
    fake_sim.clear()
    assert grid(tmp_path, "--speed", "6.0", "--time-step", "0.0005", "--resume") == 0
    assert fake_sim == []


def test_a_throws_record_matches_exactly(fake_sim, tmp_path, capsys):
    """The same targets at a speed off by one part in 1e15: another throw."""
    assert grid(tmp_path, "--speed", "6.0") == 0
    capsys.readouterr()
    assert grid(tmp_path, "--speed", repr(6.0 + 1e-15), "--resume") == 2
    assert "the throws differ" in one_line(capsys.readouterr().err)


def test_resume_without_a_scenario_record_is_refused(fake_sim, tmp_path, capsys):
    assert grid(tmp_path) == 0
    (tmp_path / "out" / "scenario.yaml").unlink()
    capsys.readouterr()
    assert grid(tmp_path, "--resume") == 2
    assert "has results but no scenario.yaml" in one_line(capsys.readouterr().err)


def test_resume_of_a_folder_without_throws_yaml_checks_the_rows(fake_sim, tmp_path, capsys):
    """A folder of an older catchbot: the rows' own initial states are the record."""
    assert grid(tmp_path) == 0
    out = tmp_path / "out"
    (out / "throws.yaml").unlink()
    capsys.readouterr()
    assert grid(tmp_path, "--resume", "--speed", "6.0") == 2
    assert "the throws differ" in one_line(capsys.readouterr().err)
    assert not (out / "throws.yaml").exists()
    fake_sim.clear()
    assert grid(tmp_path, "--resume") == 0
    assert fake_sim == [] and "test: 3" in (out / "throws.yaml").read_text()


def test_a_damaged_throws_yaml_is_refused(fake_sim, tmp_path, capsys):
    assert grid(tmp_path) == 0
    (tmp_path / "out" / "throws.yaml").write_text("throws: [{test: 1}]\n")
    capsys.readouterr()
    assert grid(tmp_path, "--resume") == 2
    assert "throws.yaml is damaged" in one_line(capsys.readouterr().err)


# ---------------------------------------------------------------------------------------------
# 2. Damaged rows are run again; intact rows are kept byte for byte.


def _damage(kind: str, header: str, lines: list[str]) -> tuple[str, list[int], list[str]]:
    """results.csv's text damaged as `kind`, the tests that must run again and the rows that
    must be kept as they are."""
    one, two, three = lines
    row99 = "99" + one[1:]
    body = {
        "torn last row": [one, two, three[:-7]],  # killed while writing it
        "torn row glued to the next": [one, two + three],
        "garbage line": [one, "garbage", two, three],
        "unbalanced quote": [one, '"oops', two, three],
        "empty line": [one, "", two, three],
        "test that is not a number": [one, "x" + two, three],
        "unknown test number": [one, two, three, row99],
        "repeated test": [one, two, three, one.replace("caught", "missed", 1)],
    }[kind]
    rerun = {
        "torn last row": [3],
        "torn row glued to the next": [2, 3],
        "test that is not a number": [2],
    }.get(kind, [])
    kept = [r for r in lines if int(r.split(",")[0]) not in rerun]
    text = header + "".join(r + "\r\n" for r in body)
    if kind == "torn last row":
        text = text[:-2]
    return text, rerun, kept


@pytest.mark.parametrize(
    "kind",
    [
        "torn last row",
        "torn row glued to the next",
        "garbage line",
        "unbalanced quote",
        "empty line",
        "test that is not a number",
        "unknown test number",
        "repeated test",
    ],
)
def test_a_resume_drops_damaged_lines_and_runs_their_tests_again(fake_sim, tmp_path, capsys, kind):
    assert grid(tmp_path) == 0
    out = tmp_path / "out"
    header = (out / "results.csv").read_bytes().decode().split("\r\n")[0] + "\r\n"
    text, rerun, kept = _damage(kind, header, data_lines(out))
    (out / "results.csv").write_bytes(text.encode())
    capsys.readouterr()
    fake_sim.clear()
    assert grid(tmp_path, "--resume") == 0
    err = capsys.readouterr().err
    assert "Traceback" not in err and "dropped line" in err
    assert fake_sim == rerun
    lines = data_lines(out)
    assert lines[: len(kept)] == kept  # every intact row, byte for byte, in its place
    assert (out / "results.csv").read_bytes().endswith(b"\r\n")
    with (out / "results.csv").open(newline="") as f:
        records = list(csv.reader(f))
    assert {len(r) for r in records} == {len(records[0])}
    assert sorted(int(r[0]) for r in records[1:]) == [1, 2, 3]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["throws"] == 3 and summary["caught"] == 3
    assert not list(out.glob("*.tmp"))


def test_read_results_leaves_out_a_torn_row(fake_sim, tmp_path):
    assert grid(tmp_path) == 0
    path = tmp_path / "out" / "results.csv"
    path.write_bytes(path.read_bytes()[:-5])
    assert [r["test"] for r in read_results(path)] == ["1", "2"]


# ---------------------------------------------------------------------------------------------
# 3. The wall time after a resume.


def test_wall_time_of_a_resumed_batch_is_labelled(fake_sim, tmp_path, capsys):
    assert grid(tmp_path) == 0
    out = tmp_path / "out"
    fresh = json.loads((out / "summary.json").read_text())
    assert fresh["throws_run"] == 3 and fresh["total_wall_time_s"] == fresh["run_wall_time_s"]
    assert fresh["throw_time_s"] == pytest.approx(3 + 6 / 8)  # 1 + test/8 for tests 1, 2, 3
    one, two, three = data_lines(out)
    (out / "results.csv").write_bytes(
        (out / "results.csv").read_bytes().replace((three + "\r\n").encode(), b"")
    )
    capsys.readouterr()
    assert grid(tmp_path, "--resume") == 0
    table = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    assert summary["throws"] == 3 and summary["throws_run"] == 1
    assert summary["total_wall_time_s"] is None  # unknown: the earlier run's is not recorded
    assert summary["run_wall_time_s"] > 0.0
    assert summary["throw_time_s"] == pytest.approx(3 + 6 / 8)  # every row's own time
    assert (
        "| all 3 throws | 22.5 h of CPU for 30 | 3.8 s summed over the throws' own wall "
        "times; this run: " in table
    )
    assert "s wall for 1 of them" in table and "earlier runs" in table


# ---------------------------------------------------------------------------------------------
# 4. Workers end with their parent.


def _alive(process) -> bool:
    import psutil

    try:
        return process.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def test_a_killed_grid_leaves_no_worker_behind(tmp_path):
    psutil = pytest.importorskip("psutil")
    throws = tmp_path / "throws.csv"
    # 40 cheap throws (~0.5 s each): the batch is far from done when it is killed
    throws.write_text(
        "test,px,py,pz,vx,vy,vz\n"
        + "".join(f"{k},0.2,0.45,0.14,0.0,-3.0,0.0\n" for k in range(1, 41))
    )
    out = tmp_path / "out"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p),
    }
    with (tmp_path / "stderr.txt").open("w") as err:
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "catchbot.cli",
                "grid",
                "--throws",
                str(throws),
                "--out",
                str(out),
                "--workers",
                "1",
                "--set",
                QUICK,
                "--no-figures",
            ],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=err,
        )
    children = []
    try:
        deadline = time.monotonic() + 90
        while len(read_results(out / "results.csv")) < 1:  # the worker is busy simulating
            assert proc.poll() is None, (tmp_path / "stderr.txt").read_text()
            assert time.monotonic() < deadline, "no throw finished in 90 s"
            time.sleep(0.1)
        children = psutil.Process(proc.pid).children(recursive=True)
        commands = [" ".join(c.cmdline()) for c in children]
        assert any("spawn_main" in c for c in commands), commands
        assert any("resource_tracker" in c for c in commands), commands
        assert proc.poll() is None
        proc.kill()
        proc.wait()
        deadline = time.monotonic() + 5
        while any(map(_alive, children)) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = [" ".join(c.cmdline()) for c in children if _alive(c)]
        assert left == [], f"still running after the parent was killed: {left}"
    finally:
        proc.kill()
        for c in children:
            if _alive(c):
                c.kill()


# ---------------------------------------------------------------------------------------------
# 5-7. Bad throws files and output folders: one line, exit 2, nothing run.


@pytest.mark.parametrize(
    "name, text, words",
    [
        (
            "syntax.yaml",
            "throws:\n  - {x: 0.1, h: 0.2\n  - {x: 0.2, h: 0.1}\n",
            "not valid YAML at line",
        ),
        ("binary.csv", b"x,h\n\xff\xfe,\x00\n", "not a text file"),
        (
            "dupes.csv",
            "test,x,h\n15,0.2,0.14\n16,0.1,0.1\n15,0.3,0.1\n",
            "test 15 is given twice (rows 1 and 3)",
        ),
        (
            "dupes.yaml",
            "- {test: 2, x: 0.1, h: 0.2}\n- {x: 0.2, h: 0.1}\n",
            "test 2 is given twice (rows 1 and 2)",
        ),
        ("extra.csv", "x,h\n0.1,0.2\n0.1,0.2,0.3\n", "row 2 has 3 cells, more than the header's 2"),
        (
            "columns.csv",
            "test,x,h,speed\n1,0.1,0.2,5\n",
            "unknown columns ['speed'] (allowed: test, x, h, px, py, pz, vx, vy, vz)",
        ),
        ("twice.csv", "x,h,x\n0.1,0.2,0.3\n", "columns ['x'] appear more than once"),
        ("keys.yaml", "- {x: 0.1, h: 0.2, hieght: 3}\n", "row 1 has unknown keys ['hieght']"),
        ("top.yaml", "speed: 4\nthrows: [{x: 0.1, h: 0.2}]\n", "unknown top-level keys ['speed']"),
        ("zero.csv", "test,x,h\n0,0.1,0.2\n", "row 1"),
        ("half.csv", "test,x,h\n1.5,0.1,0.2\n", "row 1"),
    ],
)
def test_a_bad_throws_file_is_one_line_exit_2(fake_sim, tmp_path, capsys, name, text, words):
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(ValueError, match=None) as info:
        throws_from_file(path)
    assert words in str(info.value)
    assert run_cli(["grid", "--throws", str(path), "--out", str(tmp_path / "out")]) == 2
    line = one_line(capsys.readouterr().err)
    assert words in line and str(path) in line
    assert fake_sim == [] and not (tmp_path / "out").exists()


def test_a_missing_or_unreadable_throws_file_is_one_line_exit_2(fake_sim, tmp_path, capsys):
    (tmp_path / "folder.yaml").mkdir()
    for path in (tmp_path / "none.csv", tmp_path / "folder.yaml"):
        assert run_cli(["grid", "--throws", str(path), "--out", str(tmp_path / "out")]) == 2
        line = one_line(capsys.readouterr().err)
        assert f"{path}: cannot read the throws file" in line
    assert fake_sim == []


def test_usage_errors_under_python_m_are_one_line(fake_sim, tmp_path):
    """`python -m catchbot.cli grid` too (its main is __main__'s, not catchbot.cli's): a bad
    throws file, a bad scenario and a refused resume are one line and exit 2."""
    assert grid(tmp_path) == 0  # a folder made at 5.2 m/s
    (tmp_path / "syntax.yaml").write_text("- {x: 0.1, h: 0.2\n")
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p),
    }
    for argv, words in (
        (["--throws", str(tmp_path / "syntax.yaml")], "not valid YAML"),
        (["--throws", str(tmp_path / "throws.csv"), "--scenario", "Nope"], "Nope"),
        (
            ["--throws", str(tmp_path / "throws.csv"), "--resume", "--speed", "6.0"],
            "the throws differ",
        ),
    ):
        done = subprocess.run(
            [sys.executable, "-m", "catchbot.cli", "grid", "--out", str(tmp_path / "out"), *argv],
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode == 2, done.stderr
        assert words in one_line(done.stderr)


def test_run_batch_refuses_repeated_test_numbers(tmp_path):
    throw = Throw([0.2, 0.45, 0.14], [0.0, -3.0, 0.0])
    with pytest.raises(BatchError, match="test 7 is given more than once"):
        run_batch(
            [BatchThrow(7, throw), BatchThrow(8, throw), BatchThrow(7, throw)],
            load_scenario(),
            tmp_path,
            progress=False,
        )
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("where", ["under a file", "in /proc"])
def test_an_output_folder_that_cannot_be_made_is_one_line_exit_2(fake_sim, tmp_path, capsys, where):
    (tmp_path / "away.csv").write_text("x\n")
    out = tmp_path / "away.csv" / "sub" if where == "under a file" else Path("/proc/x")
    path = tmp_path / "one.csv"
    path.write_text("x,h\n0.2,0.14\n")
    assert run_cli(["grid", "--throws", str(path), "--out", str(out)]) == 2
    line = one_line(capsys.readouterr().err)
    assert f"cannot create the output folder {out}" in line
    assert fake_sim == []


def test_an_output_folder_that_cannot_be_written_is_refused_before_any_throw(tmp_path, monkeypatch):
    def no_write(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(store.tempfile, "NamedTemporaryFile", no_write)
    with pytest.raises(BatchError, match="cannot write in the output folder .*Permission"):
        store.prepare_out_dir(tmp_path / "new")


# ---------------------------------------------------------------------------------------------
# 8. Throws that can never be caught on the plane.

INVALID = (
    "test,px,py,pz,vx,vy,vz\n"
    "1,0.2,0.45,0.14,0.0,-3.0,0.0\n"  # fine
    "2,0.2,1.0,0.1,0.0,1.0,0.0\n"  # moves away from the catch plane
    "3,0.2,30.0,0.1,0.0,-1.0,0.0\n"
)  # lands long before it


def test_an_invalid_throw_is_a_row_not_simulated_and_the_batch_goes_on(fake_sim, tmp_path, capsys):
    assert grid(tmp_path, throws=INVALID) == 1
    captured = capsys.readouterr()
    assert fake_sim == [1]
    err = [line for line in captured.err.splitlines() if line.startswith("test ")]
    assert err[0].startswith("test 2: invalid throw: the ball moves away from the catch plane")
    assert err[1].startswith("test 3: invalid throw: ")
    assert "Traceback" not in captured.err
    out = tmp_path / "out"
    rows = sorted(read_results(out / "results.csv"), key=lambda r: int(r["test"]))
    assert [r["verdict"] for r in rows] == ["caught", "invalid_throw", "invalid_throw"]
    assert "moves away" in rows[1]["note"] and rows[1]["error"] == ""
    assert rows[2]["v_WBall0_1"] == "-1.0" and rows[2]["caught"] == "False"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["verdicts"] == {"caught": 1, "invalid_throw": 2}
    assert summary["errors"] == []
    assert [e["test"] for e in summary["invalid_throws"]] == ["2", "3"]
    assert summary["max_position_error_mm"] == 5.0  # the caught throw's only
    report = (out / "report.md").read_text()
    assert "## Invalid throws (not simulated)" in report and "- test 3: " in report
    assert "| invalid throws (not simulated) | - | 2 |" in captured.out
    # a resume keeps them (the same throws and scenario: the same verdict)
    fake_sim.clear()
    assert grid(tmp_path, "--resume", throws=INVALID) == 1
    assert fake_sim == []


def test_the_grid_help_says_what_an_invalid_throw_is(capsys):
    assert run_cli(["grid", "--help"]) == 0
    help_text = " ".join(capsys.readouterr().out.split())
    assert "verdict invalid_throw" in help_text and "--resume refuses (exit 2)" in help_text


# ---------------------------------------------------------------------------------------------
# 9. Strict JSON.


def test_summary_json_has_no_nan_or_infinity(tmp_path):
    row = {
        k: str(v)
        for k, v in store._flatten(
            fake_row("", BatchThrow(1, Throw([0.2, 0.45, 0.14], [0.0, -3.0, 0.0])))
        ).items()
    }
    row.update({f"peak_torque_impact_nm_{k}": "nan" for k in range(6)})  # an all-nan column
    row["wall_time_s"] = "0.0"  # a real-time factor of inf
    row["max_position_error_mm"] = "inf"
    summary = write_report(
        [row], tmp_path, load_scenario(), wall_time_s=math.nan, workers=1, figures=False
    )
    text = (tmp_path / "summary.json").read_text()

    def refuse(name):
        raise AssertionError(f"{name} in summary.json")

    on_disk = json.loads(text, parse_constant=refuse)
    assert on_disk["mean_real_time_factor"] is None
    assert on_disk["max_position_error_mm"] is None
    assert on_disk["max_impact_torque_nm"] == dict.fromkeys(on_disk["max_peak_torque_nm"])
    assert on_disk["total_wall_time_s"] is None and on_disk["run_wall_time_s"] is None
    assert "| max position error (whole run) | 13.6 mm | - |" in summary["table_markdown"]


def test_the_summary_counts_the_runs_held_at_a_torque_limit():
    from catchbot.report import summarize

    def row(test, wrist, elbow, ratio):
        r = {"test": test, "verdict": "caught", "caught": "True", "plan_torque_ratio": ratio}
        r.update({f"peak_torque_over_limit_{k}": "0.2" for k in range(6)})
        r["peak_torque_over_limit_3"], r["peak_torque_over_limit_5"] = elbow, wrist
        return r

    summary = summarize(
        [row(1, "1.0", "0.5", "0.59"), row(2, "1.0", "1.0", "0.3"), row(3, "0.98", "0.5", "")]
    )
    assert summary["runs_at_torque_limit"] == {"elbow": 1, "wrist": 2}
    assert summary["max_plan_torque_ratio"] == 0.59
