"""Every option applied or refused, every refusal one line that says where (issue 33; its
defect numbers are in the tests' names). Batches run without simulating (batch_fakes); `catch`
is refused before any simulation, or its simulation replaced."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from batch_fakes import install_fake_sim
from helpers import run, strict_json

from catchbot import cli, experiment
from catchbot.batch import MAX_THROWS, read_results, throws_from_file
from catchbot.experiment import Throw
from catchbot.kinematics import JOINT_NAMES
from catchbot.region import write_region
from catchbot.scenario import ARM_JOINTS, Scenario, arm_gain_bounds, load_scenario

ROOT = Path(__file__).resolve().parents[1]
TARGETS = "test,x,h\n1,0.0,0.0\n2,0.2,0.14\n3,0.4,0.35\n"


@pytest.fixture
def fake_sim(monkeypatch):
    return install_fake_sim(monkeypatch)


@pytest.fixture
def no_simulation(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("simulated although the input was refused")

    monkeypatch.setattr(experiment, "run_catch", refuse)


def refused(argv) -> str:
    """The one line of a refused command (exit 2, nothing on stdout, no traceback)."""
    status, out, err = run(argv)
    assert status == 2, (status, out, err)
    assert "Traceback" not in err and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


# ---------------------------------------------------------------------------------------------
# Defect 2: a grid's size.


def test_d2_a_huge_grid_is_refused_before_any_throw_is_made(fake_sim, tmp_path, monkeypatch):
    made = []
    at_target = Throw.at_target

    def counting(*args, **kwargs):
        made.append(1)
        assert len(made) < 1000, "made throws of a 1e10-throw grid before refusing it"
        return at_target(*args, **kwargs)

    monkeypatch.setattr(Throw, "at_target", staticmethod(counting))
    started = time.monotonic()
    line = refused(["grid", "--nx", "100000", "--nh", "100000", "--out", str(tmp_path / "o")])
    assert f"at most {MAX_THROWS} are allowed" in line and "100000 x 100000" in line
    assert made == [] and fake_sim == [] and time.monotonic() - started < 10
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------------------------------------
# Defect 3: region's speeds, and no NaN in JSON.


@pytest.mark.parametrize("speeds", [["100", "200"], ["0", "5"], ["5", "31"]])
def test_d3_region_speeds_have_a_throws_bounds(speeds, fake_sim, tmp_path, no_simulation):
    line = refused(["region", "--throws", "2", "--speed-range", *speeds, "--out", str(tmp_path)])
    assert "--speed-range must be speeds in (0, 30] m/s" in line
    assert fake_sim == []
    # the same bound as catch's --speed
    assert "(0, 30] m/s" in refused(["catch", "--target", "0.2", "0.14", "--speed", "31"])


def test_d3_a_region_without_simulated_throws_writes_strict_json(tmp_path):
    rows = [{"test": "1", "verdict": "invalid_throw", "caught": "False"}]
    summary = write_region(rows, tmp_path, wall_time_s=float("nan"), figures=False)
    on_disk = strict_json((tmp_path / "summary.json").read_text())
    assert on_disk["catch_rate"] is None and summary["catch_rate"] is None
    assert on_disk["wall_time_s"] is None and on_disk["simulated"] == 0


def test_d3_the_region_command_prints_and_writes_strict_json(fake_sim, tmp_path):
    status, out, err = run(["region", "--throws", "3", "--out", str(tmp_path), "--no-figures"])
    assert status == 0, err
    printed = strict_json(out[: out.index("\n}\n") + 2])
    assert printed["throws"] == 3 and printed["caught"] == 3
    assert strict_json((tmp_path / "summary.json").read_text())["throws"] == 3


def test_d3_the_camera_study_writes_strict_json(fake_sim, tmp_path):
    """The fake rows have no prediction errors: the medians are NaN, study.json null."""
    status, _, err = run(
        ["camera-study", "--seeds", "0", "--noises-mm", "2", "--out", str(tmp_path / "s")]
    )
    assert status == 0, err
    (cell,) = strict_json((tmp_path / "s" / "study.json").read_text())
    assert cell["lead_error_median_mm"] is None and cell["caught"] == 30


# ---------------------------------------------------------------------------------------------
# Defect 4: options applied or refused, never dropped.


def test_d4_a_range_without_a_count_is_applied(fake_sim, tmp_path):
    status, _, err = run(["grid", "--x-range", "0", "0.2", "--out", str(tmp_path), "--no-figures"])
    assert status == 0, err
    rows = read_results(tmp_path / "results.csv")
    xs = sorted({float(r["target_x"]) for r in rows})
    hs = sorted({float(r["target_h"]) for r in rows})
    assert len(rows) == 30
    np.testing.assert_array_equal(xs, np.linspace(0.0, 0.2, 5))
    np.testing.assert_array_equal(hs, np.linspace(0.0, 0.35, 6))


@pytest.mark.parametrize("grid_option", [["--nx", "3"], ["--nh", "2"], ["--h-range", "0", "1"]])
def test_d4_a_throws_file_with_a_grid_is_refused(grid_option, fake_sim, tmp_path):
    (tmp_path / "t.csv").write_text(TARGETS)
    line = refused(
        ["grid", "--throws", str(tmp_path / "t.csv"), *grid_option, "--out", str(tmp_path / "o")]
    )
    assert "--throws FILE gives the throws" in line and grid_option[0] in line
    assert fake_sim == []


# ---------------------------------------------------------------------------------------------
# Defects 7 and 8: repeated values in camera-study and sweep.


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--noises-mm", "5", "5.0000001"], "would share the folder"),
        (["--noises-mm", "5", "5"], "--noises-mm repeats 5"),
        (["--rates-hz", "100", "100"], "--rates-hz repeats 100"),
    ],
)
def test_d7_camera_study_cells_that_collide_are_refused(argv, words, fake_sim, tmp_path):
    line = refused(["camera-study", "--seeds", "0", *argv, "--out", str(tmp_path / "s")])
    assert words in line and fake_sim == []
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--speeds", "5", "5", "--elevations", "45", "45"], "--elevations repeats 45"),
        (["--speeds", "5", "6", "5"], "--speeds repeats 5"),
    ],
)
def test_d8_sweep_duplicates_are_refused(argv, words, fake_sim, tmp_path):
    line = refused(["sweep", *argv, "--out", str(tmp_path / "s")])
    assert words in line and fake_sim == []


# ---------------------------------------------------------------------------------------------
# Defects 11 and 17: throws files.


def test_d11_a_row_with_a_target_and_a_state_is_refused(tmp_path, fake_sim):
    path = tmp_path / "both.csv"
    path.write_text("test,x,h,px,py,pz,vx,vy,vz\n1,0.2,0.14,0.2,1.0,0.1,0,-3,1\n")
    with pytest.raises(ValueError, match="row 1 has both a target"):
        throws_from_file(path)
    line = refused(["grid", "--throws", str(path), "--out", str(tmp_path / "o")])
    assert "row 1 has both a target (x, h) and a state" in line and fake_sim == []


def test_d17_a_csv_with_a_byte_order_mark_is_read(tmp_path, fake_sim):
    path = tmp_path / "excel.csv"
    path.write_bytes("\ufeff".encode() + TARGETS.encode())
    assert [t.test for t in throws_from_file(path)] == [1, 2, 3]
    status, _, err = run(["grid", "--throws", str(path), "--out", str(tmp_path / "o")])
    assert status == 0, err
    assert fake_sim == [1, 2, 3]


# ---------------------------------------------------------------------------------------------
# Defect 12: show-arm's outputs.


@pytest.mark.parametrize(
    "where, words",
    [
        ("a folder", "is a folder"),
        ("arm.txt", "--out must be a .png file"),
        ("under a file", "--out: cannot write"),
        ("under /proc", "--out: cannot write"),
        ("html under a file", "--html: cannot write"),
    ],
)
def test_d12_show_arm_outputs_are_one_line_errors(where, words, tmp_path, monkeypatch):
    import catchbot.render

    monkeypatch.setattr(catchbot.render, "draw_arm", lambda *a, **k: pytest.fail("drew"))
    (tmp_path / "file").write_text("")
    (tmp_path / "dir.png").mkdir()
    argv = {
        "a folder": ["--out", str(tmp_path / "dir.png")],
        "arm.txt": ["--out", str(tmp_path / "arm.txt")],
        "under a file": ["--out", str(tmp_path / "file" / "arm.png")],
        "under /proc": ["--out", "/proc/catchbot/arm.png"],
        "html under a file": [
            "--out",
            str(tmp_path / "arm.png"),
            "--html",
            str(tmp_path / "file" / "a.html"),
        ],
    }[where]
    assert words in refused(["show-arm", *argv])


# ---------------------------------------------------------------------------------------------
# Defect 13: Ctrl-C at start-up.


def main_status(argv) -> int:
    """cli.main's status; a KeyboardInterrupt escaping it fails the test (it would stop
    pytest itself)."""
    try:
        return cli.main(argv)
    except KeyboardInterrupt:
        pytest.fail("the Ctrl-C escaped main: a traceback, exit -2")
    except ImportError as e:
        pytest.fail(f"the interrupted import escaped main: {e!r}")


def test_d13_a_ctrl_c_while_the_command_line_starts_is_exit_130(monkeypatch, capsys):
    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert main_status(["catch", "--target", "0.2", "0.14"]) == 130
    assert capsys.readouterr().err.strip() == "catchbot: interrupted"

    def broken_import():
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise ImportError("initialization failed") from None

    monkeypatch.setattr(cli, "build_parser", broken_import)
    assert main_status(["catch", "--target", "0.2", "0.14"]) == 130
    assert "interrupted" in capsys.readouterr().err


@pytest.fixture
def python_sigint():
    """A real SIGINT's premise: Python's own handler, on the main thread. A process started
    with SIGINT ignored (a shell's background job is) has none, and SigintWatch then leaves the
    signal alone; the handler it had comes back after the test."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        pytest.skip("a real SIGINT needs the main thread")
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_d13_a_ctrl_c_a_library_swallows_is_not_lost(monkeypatch, capsys, python_sigint):
    """A real SIGINT while the command line starts, which a library catches and carries on from
    (an optional import's fallback, after an interrupted extension's ImportError): main still
    ends with 130 and 'interrupted'. The negative control, main's SIGINT count turned off:
    the interrupt is lost and the command goes on to its usage error (2)."""
    real = cli.build_parser

    def swallowing():
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            pass  # the library's fallback
        return real()

    monkeypatch.setattr(cli, "build_parser", swallowing)
    assert main_status(["catch", "--target", "0.2"]) == 130
    assert capsys.readouterr().err.strip() == "catchbot: interrupted"
    monkeypatch.setattr(cli.cli_interrupt.SigintWatch, "__enter__", lambda self: self)
    with pytest.raises(SystemExit) as usage:  # (argparse's own exit)
        main_status(["catch", "--target", "0.2"])
    assert usage.value.code == 2
    assert "interrupted" not in capsys.readouterr().err


def test_d13_a_ctrl_c_cpython_can_only_report_is_not_lost(monkeypatch, capsys, python_sigint):
    """A SIGINT whose handler runs in a weakref callback (as in importlib's module locks, a
    Ctrl-C 0.1 s into a real catch): CPython reports the KeyboardInterrupt as unraisable and
    carries on. main ends with 130 and only 'interrupted' on stderr. The negative control,
    without the watch: CPython's 'Exception ignored' and the command carries on."""
    import weakref

    real = cli.build_parser

    class Lock:
        pass

    def with_a_callback():
        lock = Lock()
        ref = weakref.ref(lock, lambda _: signal.raise_signal(signal.SIGINT))
        del lock  # (the callback runs here, the handler in it)
        assert ref() is None
        return real()

    reported = []  # (what CPython's own hook would print as "Exception ignored")
    monkeypatch.setattr(sys, "unraisablehook", lambda u: reported.append(u.exc_type))
    monkeypatch.setattr(cli, "build_parser", with_a_callback)
    assert main_status(["catch", "--target", "0.2"]) == 130
    assert capsys.readouterr().err.strip() == "catchbot: interrupted"
    assert reported == []
    monkeypatch.setattr(cli.cli_interrupt.SigintWatch, "__enter__", lambda self: self)
    with pytest.raises(SystemExit) as usage:  # (argparse's own exit: it carried on)
        main_status(["catch", "--target", "0.2"])
    assert usage.value.code == 2 and reported == [KeyboardInterrupt]


def test_d13_a_ctrl_c_in_an_import_ends_the_process_without_finalising(
    monkeypatch, capsys, tmp_path
):
    """A Ctrl-C that stops an import (here a module that raises it as it loads) leaves a module
    half-initialised: the program then ends by os._exit, its output flushed, not through the
    interpreter's finalisation (which aborted once in CI after an interrupted extension). The
    negative control: a Ctrl-C in the command's own code ends by sys.exit as usual."""
    from catchbot import cli_interrupt

    (tmp_path / "half_imported.py").write_text("raise KeyboardInterrupt\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    exits = []

    class Ended(Exception):
        """What the stand-in of os._exit raises."""

    def os_exit(status):
        exits.append(status)
        raise Ended

    monkeypatch.setattr(cli_interrupt.os, "_exit", os_exit)
    monkeypatch.setattr(sys, "argv", ["catchbot", "catch", "--target", "0.2", "0.14"])

    def importing(args):
        import half_imported  # noqa: F401

    def computing(args):
        raise KeyboardInterrupt

    for command, half in ((importing, True), (computing, False)):
        exits.clear()
        monkeypatch.setattr(cli_interrupt, "_HALF_IMPORTED", [False])
        monkeypatch.setattr(cli, "cmd_catch", command)
        if half:
            with pytest.raises(Ended):
                cli.console_main()
            assert exits == [130]
        else:
            with pytest.raises(SystemExit) as e:
                cli.console_main()
            assert e.value.code == 130 and exits == []
        assert capsys.readouterr().err.strip() == "catchbot catch: interrupted"


def test_d13_a_ctrl_c_early_in_a_real_catch_is_exit_130():
    """SIGINT at times across the start-up (Python's, Drake's and scipy's imports, the parser,
    the first plan): always 130, 'interrupted', no traceback (an interrupted extension's
    initialisation, an ImportError, included). A signal that comes while the interpreter itself
    starts (a loaded machine, the earliest delays) is CPython's, before any of catchbot runs:
    before its handler is installed SIGINT kills the process with nothing written (a shell
    shows 130 too), during its own initialisation CPython stops with "Fatal Python error:
    init_..."; most delays must reach Python's handler."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    handled = 0
    for delay in (0.2, 0.4, 0.6, 0.7, 0.8, 0.9, 1.2):
        proc = subprocess.Popen(
            [sys.executable, "-m", "catchbot.cli", "catch", "--target", "0.2", "0.14"],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            # SIGINT at its default, as at a terminal: a background job of a non-interactive
            # shell starts with it ignored, and an ignored SIGINT is inherited (CPython then
            # installs no handler, and the Ctrl-C does nothing).
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
        if proc.returncode == -signal.SIGINT or err.startswith("Fatal Python error: init_"):
            assert proc.returncode in (-signal.SIGINT, 1) and "catchbot" not in err, (delay, err)
            continue
        assert proc.returncode == 130, (delay, err)
        assert "interrupted" in err and "Traceback" not in err
        handled += 1
    assert handled >= 4


# ---------------------------------------------------------------------------------------------
# Defects 15, 16: the final scenario validated once; a name or key given twice.


class Simulated(Exception):
    """What the stand-in of run_catch raises: the command got to the simulation."""


def test_d15_set_is_validated_with_the_flags_applied_once(monkeypatch):
    validated, ran = [], []
    validate = Scenario.validate

    def counting(self):
        validated.append(self.plant.time_step)
        validate(self)

    def fake_run_catch(scenario, throw, **kwargs):
        ran.append(scenario)
        raise Simulated

    monkeypatch.setattr(Scenario, "validate", counting)
    monkeypatch.setattr(experiment, "run_catch", fake_run_catch)
    with pytest.raises(Simulated):
        run(
            [
                "catch",
                "--target",
                "0.2",
                "0.14",
                "--time-step",
                "0.001",
                "--set",
                "{plant: {time_step: 0.002}}",
            ]
        )
    assert validated == [0.001]  # once, the final scenario
    assert ran[0].plant.time_step == 0.001


def test_d15_several_sets_apply_in_turn(monkeypatch):
    ran = []

    def fake_run_catch(scenario, throw, **kwargs):
        ran.append(scenario)
        raise Simulated

    monkeypatch.setattr(experiment, "run_catch", fake_run_catch)
    with pytest.raises(Simulated):
        run(
            [
                "catch",
                "--target",
                "0.2",
                "0.14",
                "--set",
                "{plan: {hold_s: 0.3}}",
                "--set",
                "{grasp: {squeeze_rad: 0.2}}",
            ]
        )
    assert ran[0].plan.hold_s == 0.3 and ran[0].grasp.squeeze_rad == 0.2


@pytest.mark.parametrize(
    "text, words",
    [
        ("Defaults: {}\nDefaults: {random_seed: 3}\n", "the key 'Defaults' appears twice"),
        ("Defaults:\n  random_seed: 1\n  random_seed: 2\n", "the key 'random_seed' appears twice"),
    ],
)
def test_d16_a_scenario_file_with_a_name_twice_is_refused(text, words, tmp_path, no_simulation):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match=words):
        load_scenario("Defaults", path)
    line = refused(["catch", "--target", "0.2", "0.14", "--scenario-file", str(path)])
    assert words in line and str(path) in line


def test_d16_a_key_twice_in_set_or_a_throws_file_is_refused(tmp_path, no_simulation):
    line = refused(["catch", "--target", "0.2", "0.14", "--set", "{plan: {hold_s: 1, hold_s: 2}}"])
    assert "the key 'hold_s' appears twice" in line
    path = tmp_path / "t.yaml"
    path.write_text("- {x: 0.1, h: 0.2, x: 0.3}\n")
    with pytest.raises(ValueError, match="the key 'x' appears twice"):
        throws_from_file(path)


def test_d16_yaml_merges_may_still_override(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("base: &b {random_seed: 1}\nDefaults:\n  <<: *b\n  random_seed: 2\n")
    assert load_scenario("Defaults", path).random_seed == 2


# ---------------------------------------------------------------------------------------------
# Defect 18: errors that say where.


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--set", "{plan: {hold_s: abc}}"], "plan.hold_s: could not convert string to float"),
        (["--set", "{contact: {ball: {bogus: 1}}}"], "contact.ball has no field 'bogus'"),
        (["--set", "{plan: {bogus: 1}}"], "plan has no field 'bogus' (its fields: hold_s"),
        (["--set", "{plan: {facing_enough_deg: -1}}"], "facing_enough_deg must be in [0, 180]"),
        (
            ["--set", "{hand_feedforward_max_slant_deg: 200}"],
            "hand_feedforward_max_slant_deg is 200.0; it must be in [0, 180]",
        ),
        (["--noise-mm", "-1"], "--noise-mm is -1 mm; it must be in [0, 100] mm"),
        (["--sensor-rate", "5000"], "--sensor-rate is 5000 Hz; it must be in [1, 1000] Hz"),
        (["--speed", "1e-320"], "m/s is too small"),
        (
            ["--set", "{arm_gains: {kp: [1e12, 1000, 1500, 1000, 600, 500]}}"],
            "arm_gains.kp[0] (shoulder_1) is 1e+12 N m/rad; it must be in [0, 150000]",
        ),
        (
            ["--set", "{arm_gains: {kd: [5, 3, 5, 3, 2, 1e6]}}"],
            "arm_gains.kd[5] (wrist) is 1e+06 N m s/rad; it must be in [0, 1500]",
        ),
        (
            ["--set", "{hand_gains: {kp: 1e12}}"],
            "hand_gains.kp is 1000000000000.0; it must be in (0, 100]",
        ),
    ],
)
def test_d18_an_error_names_the_field_and_its_range(argv, words, no_simulation):
    line = refused(["catch", "--target", "0.2", "0.14", *argv])
    assert words in line, line
    assert "noise_m" not in line


def test_d18_a_huge_value_is_cut_in_the_error(no_simulation):
    value = "x" * 120_000
    line = refused(["catch", "--target", "0.2", "0.14", "--set", f"{{plan: {{hold_s: {value}}}}}"])
    assert len(line) < 600 and "characters cut" in line and "plan.hold_s" in line
    line = refused(["catch", "--target", "0.2", value])
    assert len(line) < 600 and "characters cut" in line and "--target" in line


def test_d18_the_gain_bounds_come_from_the_motors_limits():
    import yaml

    limits = yaml.safe_load((ROOT / "sdf" / "actuator_limits.yaml").read_text())["effort_limits_Nm"]
    assert ARM_JOINTS == tuple(JOINT_NAMES)
    bounds = arm_gain_bounds()
    assert bounds["kp"] == tuple(limits[j] / 1e-3 for j in JOINT_NAMES)
    defaults = Scenario().arm_gains
    assert all(k < 0.04 * b for k, b in zip(defaults.kp, bounds["kp"]))  # Table 5.2's: < 4 %
    assert all(k < 0.04 * b for k, b in zip(defaults.kd, bounds["kd"]))
    at_bound = load_scenario(overrides=f"{{arm_gains: {{kp: {list(bounds['kp'])}}}}}")
    assert at_bound.arm_gains.kp == list(bounds["kp"])  # the bound itself is allowed
