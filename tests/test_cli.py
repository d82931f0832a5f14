"""`catchbot catch` and the command line's contract: its JSON, its files, its exit status
(0 caught, 1 any other verdict, 2 a usage error with a one-line message and no traceback).

In-process through catchbot.cli.main, except one test of the installed console script. Real
catches: the grid centre (with --json and --plots, once for the module) and one unreachable
throw; the other runs are cut to 0.05 s of simulated time with --set."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import QUICK, QUICK_BALL, run, run_cli

from catchbot.ballistics import plane_crossing

FIELDS = {  # at least these, with these types (None where the contract allows it)
    "verdict": str,
    "caught": bool,
    "in_bin": bool,
    "catch_time_s": float,
    "catch_point_m": list,
    "max_position_error_mm": float,
    "mean_position_error_mm": float,
    "max_position_error_before_catch_mm": float,
    "max_orientation_error_deg": float,
    "mean_orientation_error_deg": float,
    "max_geodesic_error_deg": float,
    "peak_torque_nm": list,
    "ball_final_position_m": list,
    "held_until_s": float,
    "sim_time_s": float,
    "wall_time_s": float,
}


def one_json_object(out: str) -> dict:
    assert out.count("\n") == 1 and out.endswith("\n"), out  # one line, nothing else
    result = json.loads(out)
    assert isinstance(result, dict)
    return result


@pytest.fixture(scope="module")
def centre_catch(tmp_path_factory):
    """The grid's centre throw (test 15), the thesis's way, with --json and --plots (capsys is
    function-scoped, so this captures by hand)."""
    plots = tmp_path_factory.mktemp("plots")
    status, out, err = run(["catch", "--target", "0.2", "0.14", "--json", "--plots", str(plots)])
    return status, out, err, plots


# ---------------------------------------------------------------------------------------------
# A real catch


def test_centre_throw_is_caught_exit_0(centre_catch):
    status, out, err, _ = centre_catch
    assert status == 0, err
    assert "Traceback" not in err
    r = one_json_object(out)
    assert r["verdict"] == "caught" and r["caught"] is True and r["in_bin"] is True


def test_catch_json_fields_and_types(centre_catch):
    r = one_json_object(centre_catch[1])
    for key, kind in FIELDS.items():
        assert key in r, key
        assert isinstance(r[key], kind), (key, r[key])
    assert len(r["catch_point_m"]) == 3 and len(r["ball_final_position_m"]) == 3
    assert len(r["peak_torque_nm"]) == 6
    assert all(
        isinstance(x, float) and math.isfinite(x)
        for x in r["catch_point_m"] + r["ball_final_position_m"] + r["peak_torque_nm"]
    )
    assert all(x > 0.0 for x in r["peak_torque_nm"])
    for key in (
        "max_position_error_mm",
        "mean_position_error_mm",
        "max_position_error_before_catch_mm",
        "max_orientation_error_deg",
        "mean_orientation_error_deg",
        "max_geodesic_error_deg",
    ):
        assert 0.0 <= r[key] < 1e3, key
    assert r["mean_position_error_mm"] <= r["max_position_error_mm"]
    assert r["max_position_error_before_catch_mm"] <= r["max_position_error_mm"]
    assert r["mean_orientation_error_deg"] <= r["max_orientation_error_deg"]


def test_catch_target_is_the_thesis_throw(centre_catch):
    """5.2 m/s at 45 deg, crossing the catch plane at (0.2, 0.35, 0.14) m in W."""
    r = one_json_object(centre_catch[1])
    np.testing.assert_allclose(r["catch_point_m"], [0.2, 0.35, 0.14], atol=1e-6)
    v0 = np.array(r["v_WBall0"])
    assert np.linalg.norm(v0) == pytest.approx(5.2)
    assert math.degrees(math.atan2(v0[2], -v0[1])) == pytest.approx(45.0)
    assert v0[0] == 0.0
    crossing = plane_crossing(r["p_WBall0"], r["v_WBall0"])
    np.testing.assert_allclose(crossing.p_WBall, [0.2, 0.35, 0.14], atol=1e-9)
    assert r["catch_time_s"] == pytest.approx(crossing.time, abs=1e-3)
    assert r["target"] == [0.2, 0.14]


def test_caught_ball_is_held_to_the_release_and_ends_in_the_bin(centre_catch):
    r = one_json_object(centre_catch[1])
    assert r["catch_time_s"] <= r["held_until_s"]
    assert r["held_until_s"] >= r["release_time_s"] - 2 * r["time_step_s"]
    assert r["sim_time_s"] >= 2.2 and r["wall_time_s"] > 0.0
    # Inside the bin (floor at z = -0.8, rim 0.25 m above it): the run ends once the ball is
    # trapped there, bouncing or rolling too slowly to climb over the rim.
    assert r["ball_final_position_m"][2] < -0.8 + 0.25 - 0.025
    assert r["outcome_decided_s"] == pytest.approx(r["sim_time_s"])
    # the thesis's figures for its grid (section 6.3): this throw must do at least as well
    assert r["max_position_error_before_catch_mm"] < 8.4
    assert r["max_position_error_mm"] < 13.6
    assert r["max_orientation_error_deg"] < 4.3


def test_plots_are_written(centre_catch):
    plots = centre_catch[3]
    for name in ("position_error", "orientation_error", "torques", "torques_catch"):
        data = (plots / f"{name}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, name


# ---------------------------------------------------------------------------------------------
# Throws that are not caught: exit 1


def test_unreachable_throw_exits_1_with_the_reason(capsys):
    """1.1 m beyond the grid's edge (x = 0.4 m): the arm cannot reach it."""
    assert run_cli(["catch", "--target", "1.5", "0.0"]) == 1
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    assert out.startswith("verdict: unreachable  (the catch point is out of the arm's reach")
    assert "in the bin: no" in out


def test_missed_ball_position_throw_exits_1(capsys):
    assert run_cli(["catch", *QUICK_BALL, "--json"]) == 1
    r = one_json_object(capsys.readouterr().out)
    assert r["verdict"] != "caught" and r["caught"] is False and r["in_bin"] is False
    assert r["held_until_s"] is None
    assert r["p_WBall0"] == [0.2, 0.45, 0.14] and r["v_WBall0"] == [0.0, -3.0, 0.0]
    np.testing.assert_allclose(
        r["catch_point_m"], plane_crossing(r["p_WBall0"], r["v_WBall0"]).p_WBall
    )
    assert r["sim_time_s"] == pytest.approx(0.05)


def test_simulation_options_reach_the_scenario(capsys):
    assert (
        run_cli(
            [
                "catch",
                *QUICK_BALL,
                "--json",
                "--contact",
                "hydroelastic",
                "--ik",
                "thesis",
                "--time-step",
                "0.0005",
            ]
        )
        == 1
    )
    r = one_json_object(capsys.readouterr().out)
    assert (r["contact_model"], r["ik_method"], r["time_step_s"]) == (
        "hydroelastic",
        "thesis",
        0.0005,
    )


def test_speed_and_elevation_change_the_throw_not_the_target(capsys):
    run_cli(
        [
            "catch",
            "--target",
            "0.1",
            "0.21",
            "--speed",
            "4",
            "--elevation",
            "30",
            "--set",
            QUICK,
            "--json",
        ]
    )
    r = one_json_object(capsys.readouterr().out)
    np.testing.assert_allclose(r["v_WBall0"], [0.0, -4.0 * math.cos(math.radians(30)), 2.0])
    np.testing.assert_allclose(
        plane_crossing(r["p_WBall0"], r["v_WBall0"]).p_WBall, [0.1, 0.35, 0.21], atol=1e-9
    )
    np.testing.assert_allclose(r["catch_point_m"], [0.1, 0.35, 0.21], atol=1e-6)


def test_html_recording(tmp_path, capsys):
    html = tmp_path / "catch.html"
    assert run_cli(["catch", *QUICK_BALL, "--html", str(html)]) == 1
    text = html.read_text()
    assert "<html" in text and '"animation"' in text
    assert f"recording in {html}" in capsys.readouterr().out


# ---------------------------------------------------------------------------------------------
# Usage errors: exit 2, one line on stderr, no traceback, nothing simulated


USAGE_ERRORS = {
    "moving away": (
        ["--ball-position", "0.2", "1.0", "0.1", "--ball-velocity", "0", "1", "0"],
        "moves away",
    ),
    "behind the plane": (
        ["--ball-position", "0.2", "0.2", "0.1", "--ball-velocity", "0", "-1", "0"],
        "not in front of the catch plane",
    ),
    "lands first": (
        ["--ball-position", "0.2", "5.0", "0.1", "--ball-velocity", "0", "-0.5", "0"],
        "lands",
    ),
    "speed -1": (["--target", "0.2", "0.14", "--speed", "-1"], "speed"),
    "speed 0": (["--target", "0.2", "0.14", "--speed", "0"], "speed"),
    "elevation 90": (["--target", "0.2", "0.14", "--elevation", "90"], "elevation"),
    "target and ball": (
        [
            "--target",
            "0.2",
            "0.14",
            "--ball-position",
            "0.2",
            "1",
            "0.1",
            "--ball-velocity",
            "0",
            "-1",
            "0",
        ],
        "either --target",
    ),
    "no throw": ([], "--target"),
    "position only": (["--ball-position", "0.2", "1", "0.1"], "--ball-velocity"),
    "bad --set key": (["--target", "0.2", "0.14", "--set", "{plan: {hold_ss: 0.3}}"], "hold_ss"),
    "bad --set value": (["--target", "0.2", "0.14", "--set", "{plan: {hold_s: -1}}"], "hold_s"),
    "unknown scenario": (
        ["--target", "0.2", "0.14", "--scenario", "NoSuchScenario"],
        "NoSuchScenario",
    ),
    "missing scenario file": (
        ["--target", "0.2", "0.14", "--scenario-file", "/nonexistent/s.yaml"],
        "/nonexistent/s.yaml",
    ),
    "time step 1 s": (["--target", "0.2", "0.14", "--time-step", "1"], "time step"),
    "time step < 0": (["--target", "0.2", "0.14", "--time-step", "-0.001"], "time step"),
}


def _check_usage_error(argv, words, capsys):
    status = run_cli(["catch", *argv])
    out, err = capsys.readouterr()
    assert status == 2, (out, err)
    assert "Traceback" not in err
    assert words in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("catchbot catch: error: ")
    assert out == ""


@pytest.mark.parametrize("argv, words", USAGE_ERRORS.values(), ids=USAGE_ERRORS.keys())
def test_usage_error(argv, words, capsys):
    _check_usage_error(argv, words, capsys)


ARGPARSE_ERRORS = {
    "nan": (["--target", "nan", "0.1"], "finite"),
    "inf velocity": (
        ["--ball-position", "0.2", "1", "0.1", "--ball-velocity", "0", "inf", "0"],
        "finite",
    ),
    "not a number": (["--target", "0.2", "abc"], "must be a number"),
    "unknown contact": (["--target", "0.2", "0.14", "--contact", "soft"], "soft"),
}


@pytest.mark.parametrize("argv, words", ARGPARSE_ERRORS.values(), ids=ARGPARSE_ERRORS.keys())
def test_argparse_error_exits_2_with_the_reason_last(argv, words, capsys):
    assert run_cli(["catch", *argv]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert words in err.strip().splitlines()[-1]


@pytest.mark.parametrize("argv, words", ARGPARSE_ERRORS.values(), ids=ARGPARSE_ERRORS.keys())
def test_argparse_error_is_one_line(argv, words, capsys):
    _check_usage_error(argv, words, capsys)


@pytest.mark.parametrize("overrides", ["{plan: [", "plan: 3"])
def test_malformed_set_yaml_is_a_usage_error(overrides, capsys):
    _check_usage_error(["--target", "0.2", "0.14", "--set", overrides], "bad scenario", capsys)


# ---------------------------------------------------------------------------------------------
# The installed console script


def test_console_script_help_and_usage_error():
    script = Path(sys.executable).with_name("catchbot")
    assert script.exists(), script
    help_run = subprocess.run([str(script), "--help"], capture_output=True, text=True, timeout=120)
    assert help_run.returncode == 0, help_run.stderr
    for command in ("catch", "grid", "show-arm"):
        assert command in help_run.stdout
    bad = subprocess.run(
        [str(script), "catch", "--target", "0.2", "0.14", "--speed", "-1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2
    assert bad.stdout == ""
    assert bad.stderr.strip().splitlines() == [
        "catchbot catch: error: the throw speed must be in (0, 30] m/s, got -1"
    ]


def test_no_command_prints_help_and_exits_2(capsys):
    assert run_cli([]) == 2
    assert "usage: catchbot" in capsys.readouterr().out
