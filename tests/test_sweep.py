"""`catchbot sweep`: throws at one catch point over speeds and elevations."""

import pytest
from helpers import run_cli

from catchbot.sweep import Sweep, sweep_throws


def test_sweep_throws_cross_the_plane_at_the_target_with_their_speed_and_elevation():
    import math

    import numpy as np

    from catchbot.ballistics import plane_crossing

    throws = sweep_throws((0.2, 0.14), [25.0, 65.0], [4.0, 7.0])
    assert [t.test for t in throws] == [1, 2, 3, 4]
    for t, (e, v) in zip(throws, [(25, 4), (25, 7), (65, 4), (65, 7)]):
        p0, v0 = np.array(t.throw.p_WBall), np.array(t.throw.v_WBall)
        assert np.linalg.norm(v0) == pytest.approx(v)
        assert math.degrees(math.atan2(v0[2], -v0[1])) == pytest.approx(e)
        np.testing.assert_allclose(plane_crossing(p0, v0).p_WBall, [0.2, 0.35, 0.14], atol=1e-9)


def test_the_table_and_the_reasons_read_the_rows():
    rows = {
        (45.0, 5.0): {"verdict": "caught"},
        (45.0, 6.0): {
            "verdict": "hit_arm",
            "first_touch": "arm",
            "arm_touch_s": "0.61",
            "catch_orientation_shortfall_deg": "3.0",
            "note": "",
        },
    }
    sweep = Sweep((0.2, 0.14), [45.0], [5.0, 6.0], rows)
    assert sweep.caught() == 1
    assert sweep.table().splitlines()[-1] == "| 45 deg | caught | hit_arm |"
    (line,) = sweep.explanations()
    assert line.startswith(
        "45 deg, 6 m/s: hit_arm (first touched by arm; the arm's links at "
        "0.610 s; palm turned 3.0 deg"
    )


def test_a_one_throw_sweep_end_to_end(tmp_path, capsys):
    status = run_cli(
        ["sweep", "--elevations", "55", "--speeds", "5", "--out", str(tmp_path / "sweep")]
    )
    out = capsys.readouterr().out
    assert status == 0, out
    assert "| 55 deg | caught |" in out and "1 / 1 caught" in out
    assert (tmp_path / "sweep" / "sweep.md").read_text().startswith("| elevation")


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--elevations", "90"], "elevation"),
        (["--speeds", "0"], "speed"),
        (["--workers", "0"], "--workers"),
    ],
)
def test_sweep_usage_errors_are_one_line(argv, words, tmp_path, capsys):
    status = run_cli(["sweep", *argv, "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err
    assert status == 2 and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and words in err
