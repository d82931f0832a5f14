"""An output folder loses nothing (issue 33): one run at a time (a lock, tested with real
processes), a finished folder kept unless --resume or --overwrite, a header that is not the
project's refused, and a disk or a worker that fails mid-run a one-line error with every row
written before kept. Issue 33's defect numbers are in the tests' names (d1, d5, ...).

The batches are `catchbot grid` for real but for the simulation (batch_fakes: milliseconds),
except where a worker process must really die."""

import errno
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from batch_fakes import install_fake_sim, kill_on_test_2
from helpers import QUICK, run_cli

from catchbot.batch import LOCK_FILE, FolderLock, read_results, runner, store

ROOT = Path(__file__).resolve().parents[1]
TARGETS = "test,x,h\n1,0.0,0.0\n2,0.2,0.14\n3,0.4,0.35\n"
ENV = {
    **os.environ,
    "PYTHONPATH": os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p),
}


@pytest.fixture
def fake_sim(monkeypatch):
    return install_fake_sim(monkeypatch)


def grid(tmp_path, *argv, throws=TARGETS):
    path = tmp_path / "throws.csv"
    path.write_text(throws)
    return run_cli(
        ["grid", "--throws", str(path), "--out", str(tmp_path / "out"), "--no-figures", *argv]
    )


def one_line(err: str) -> str:
    """stderr's one line besides the progress lines ("2/3 throws, ...")."""
    assert "Traceback" not in err, err
    lines = [line for line in err.strip().splitlines() if not re.match(r"\d+/\d+ throws", line)]
    assert len(lines) == 1, err
    return lines[0]


def files(out: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(out.iterdir()) if p.is_file()}


# ---------------------------------------------------------------------------------------------
# Defect 1: two runs into one folder.


def _holder(out: Path) -> subprocess.Popen:
    """A real process holding out's lock (as a running batch does) until it is killed."""
    code = (
        "import sys, time\n"
        "from catchbot.batch import FolderLock\n"
        "FolderLock(sys.argv[1], command='catchbot grid --out held-for-the-test').acquire()\n"
        "print('locked', flush=True)\n"
        "time.sleep(600)\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code, str(out)], env=ENV, stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "locked"
    return proc


def test_d1_a_second_run_is_refused_naming_the_holder_and_a_killed_one_blocks_nothing(
    tmp_path, fake_sim, capsys
):
    out = tmp_path / "out"
    out.mkdir()
    (tmp_path / "throws.csv").write_text(TARGETS)
    holder = _holder(out)
    try:
        done = subprocess.run(
            [
                sys.executable,
                "-m",
                "catchbot.cli",
                "grid",
                "--throws",
                str(tmp_path / "throws.csv"),
                "--out",
                str(out),
                "--workers",
                "1",
                "--set",
                QUICK,
                "--no-figures",
            ],
            env=ENV,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert done.returncode == 2, done.stderr
        line = one_line(done.stderr)
        assert f"the output folder {out} is in use by another catchbot run" in line
        assert f"pid {holder.pid} on " in line and "held-for-the-test" in line
        assert not (out / "results.csv").exists()  # nothing written beside the holder
        # and in this process too (a run of the same folder by another process)
        assert grid(tmp_path) == 2
        assert f"pid {holder.pid}" in one_line(capsys.readouterr().err)
        assert fake_sim == []
    finally:
        holder.kill()  # SIGKILL: it cannot release anything itself
        holder.wait()
    assert holder.returncode == -signal.SIGKILL
    assert (out / LOCK_FILE).exists()  # the file stays; the kernel released its lock
    assert grid(tmp_path) == 0
    assert fake_sim == [1, 2, 3]
    assert [r["test"] for r in read_results(out / "results.csv")] == ["1", "2", "3"]


def test_d1_the_lock_is_held_for_the_whole_command_and_released_after_it(
    tmp_path, fake_sim, monkeypatch
):
    """While the batch runs (and its report is written), another process cannot take the
    folder; once the command has returned, it can."""
    seen = []
    write_report = __import__("catchbot.report", fromlist=["write_report"]).write_report

    def probing_report(rows, out_dir, *args, **kwargs):
        probe = subprocess.run(
            [
                sys.executable,
                "-c",
                "import sys\nfrom catchbot.batch import FolderLock, BatchError\n"
                "try:\n    FolderLock(sys.argv[1]).acquire()\nexcept BatchError as e:\n"
                "    print(e)\n    sys.exit(3)\n",
                str(out_dir),
            ],
            env=ENV,
            capture_output=True,
            text=True,
            timeout=120,
        )
        seen.append((probe.returncode, probe.stdout))
        return write_report(rows, out_dir, *args, **kwargs)

    monkeypatch.setattr("catchbot.report.write_report", probing_report)
    assert grid(tmp_path) == 0
    ((status, text),) = seen
    assert status == 3 and f"pid {os.getpid()}" in text
    lock = FolderLock(tmp_path / "out")
    lock.acquire()  # free again (in this process, a fresh hold)
    lock.release()


# ---------------------------------------------------------------------------------------------
# Defect 10: a finished folder is not replaced silently.


def test_d10_a_run_without_resume_into_a_finished_folder_is_refused(tmp_path, fake_sim, capsys):
    assert grid(tmp_path) == 0
    before = files(tmp_path / "out")
    capsys.readouterr()
    fake_sim.clear()
    assert grid(tmp_path, throws="x,h\n0.1,0.1\n") == 2
    line = one_line(capsys.readouterr().err)
    assert f"{tmp_path / 'out'} already holds a batch" in line
    assert "--resume" in line and "--overwrite" in line
    assert fake_sim == [] and files(tmp_path / "out") == before
    # --overwrite replaces it
    assert grid(tmp_path, "--overwrite", throws="x,h\n0.1,0.1\n") == 0
    assert [r["test"] for r in read_results(tmp_path / "out" / "results.csv")] == ["1"]
    assert run_cli(["grid", "--resume", "--overwrite"]) == 2  # one or the other


@pytest.mark.parametrize("command", ["grid", "region", "sweep", "convergence", "camera-study"])
def test_d10_the_help_says_what_overwrite_does(command, capsys):
    assert run_cli([command, "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--overwrite replace the results already in OUT" in text
    assert "a run into an OUT that holds results is refused" in text


# ---------------------------------------------------------------------------------------------
# Defect 14: a results.csv whose header is not the project's.


@pytest.mark.parametrize("damage", ["renamed", "swapped"])
def test_d14_a_resume_refuses_a_header_that_is_not_the_projects(tmp_path, fake_sim, capsys, damage):
    assert grid(tmp_path) == 0
    path = tmp_path / "out" / "results.csv"
    header, rest = path.read_text().split("\n", 1)
    names = header.split(",")
    if damage == "renamed":
        names[names.index("verdict")] = "verdikt"
    else:
        i, j = names.index("caught"), names.index("in_bin")
        names[i], names[j] = names[j], names[i]
    path.write_text(",".join(names) + "\n" + rest)
    before = files(tmp_path / "out")
    capsys.readouterr()
    fake_sim.clear()
    assert grid(tmp_path, "--resume") == 2
    line = one_line(capsys.readouterr().err)
    assert "the header of its results.csv is not this catchbot's" in line
    assert ("'verdikt'" if damage == "renamed" else "'in_bin', expected 'caught'") in line
    assert fake_sim == [] and files(tmp_path / "out") == before


# ---------------------------------------------------------------------------------------------
# Defect 5: disk and file faults.


def test_d5_a_full_disk_mid_run_is_one_line_and_keeps_the_rows_written(
    tmp_path, fake_sim, capsys, monkeypatch
):
    write = store.ResultsWriter.write
    calls = []

    def full_after_one(self, row):
        calls.append(row["test"])
        if len(calls) > 1:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self.path))
        write(self, row)

    monkeypatch.setattr(store.ResultsWriter, "write", full_after_one)
    assert grid(tmp_path) == 1
    line = one_line(capsys.readouterr().err)
    assert "cannot write the results (results.csv: No space left on device)" in line
    assert "the 1 rows written are kept in" in line and "--resume" in line
    out = tmp_path / "out"
    assert [r["test"] for r in read_results(out / "results.csv")] == ["1"]
    monkeypatch.setattr(store.ResultsWriter, "write", write)  # space again
    fake_sim.clear()
    assert grid(tmp_path, "--resume") == 0
    assert fake_sim == [2, 3]
    assert sorted(r["test"] for r in read_results(out / "results.csv")) == ["1", "2", "3"]


@pytest.mark.parametrize("name", ["results.csv", "scenario.yaml", "throws.yaml"])
def test_d5_a_folder_in_place_of_a_record_file_is_one_line(tmp_path, fake_sim, capsys, name):
    assert grid(tmp_path) == 0
    out = tmp_path / "out"
    (out / name).unlink()
    (out / name).mkdir()
    capsys.readouterr()
    for argv in (["--resume"], ["--overwrite"]):
        status = grid(tmp_path, *argv)
        line = one_line(capsys.readouterr().err)
        assert status == 2, line
        assert f"cannot use the output folder {out}" in line or "damaged" in line, line
    assert fake_sim == [1, 2, 3]  # only the first run's


def test_d5_a_report_that_cannot_be_written_is_one_line_and_keeps_the_results(
    tmp_path, fake_sim, capsys
):
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").mkdir()
    assert grid(tmp_path) == 1
    line = one_line(capsys.readouterr().err)
    assert "summary.json: Is a directory" in line
    assert len(read_results(out / "results.csv")) == 3


# ---------------------------------------------------------------------------------------------
# Defect 6: a worker process killed.


def test_d6_a_killed_worker_is_one_line_naming_the_throw_and_the_rows_are_kept(
    tmp_path, capsys, monkeypatch
):
    """A real process pool (spawn) whose worker is SIGKILLed while it runs test 2."""
    monkeypatch.setattr(runner, "run_one", kill_on_test_2)
    assert grid(tmp_path, "--workers", "1") == 1
    line = one_line(capsys.readouterr().err)
    assert "a worker process died (killed, or out of memory?) while running test 2" in line
    assert "--resume" in line
    out = tmp_path / "out"
    assert [r["test"] for r in read_results(out / "results.csv")] == ["1"]
    ran = install_fake_sim(monkeypatch)
    assert grid(tmp_path, "--resume") == 0
    assert ran == [2, 3]


# ---------------------------------------------------------------------------------------------
# Defect 9: an empty --out.


@pytest.mark.parametrize(
    "argv",
    [
        ["grid"],
        ["region", "--throws", "2"],
        ["sweep"],
        ["convergence"],
        ["camera-study", "--seeds", "0"],
        ["show-arm"],
    ],
)
def test_d9_an_empty_out_is_refused_and_nothing_is_written_here(
    argv, tmp_path, fake_sim, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    assert run_cli([*argv, "--out", ""]) == 2
    assert "--out must be a path, got an empty one" in one_line(capsys.readouterr().err)
    assert list(tmp_path.iterdir()) == [] and fake_sim == []


def test_d1_a_lock_is_taken_again_by_its_own_process_and_released_with_the_last(tmp_path):
    outer, inner = FolderLock(tmp_path), FolderLock(tmp_path)
    with outer:
        with inner:
            pass
        probe = subprocess.run(
            [
                sys.executable,
                "-c",
                "import sys\nfrom catchbot.batch import FolderLock\n"
                "FolderLock(sys.argv[1]).acquire()\n",
                str(tmp_path),
            ],
            env=ENV,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert probe.returncode == 1 and "in use by another catchbot run" in probe.stderr
    started = time.monotonic()
    probe = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys\nfrom catchbot.batch import FolderLock\n"
            "FolderLock(sys.argv[1]).acquire()\n",
            str(tmp_path),
        ],
        env=ENV,
        timeout=120,
    )
    assert probe.returncode == 0 and time.monotonic() - started < 120
