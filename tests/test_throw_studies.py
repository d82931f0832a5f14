"""The throw back's studies without simulating: the grid's throw summary from result rows, the
throw study's stated reach, the rally's partner throws (against the ballistic crossing of the
catch plane) and its longest run, and their commands' bad input."""

import numpy as np
import pytest
from helpers import run

from catchbot.ballistics import plane_crossing
from catchbot.rally import PARTNER_HAND_M, RallyCycle, format_rally, longest_run, partner_throw
from catchbot.report import catch_rate_cell
from catchbot.throw_report import format_throw_summary, throw_summary
from catchbot.throw_study import band_within, median_errors, release_residual


def _row(test, verdict, error, speed=5.0, planned=5.1):
    row = {
        "test": str(test),
        "verdict": verdict,
        "throw_error_m": "" if error is None else str(error),
    }
    row.update(throw_release_speed_m_s=str(speed), throw_planned_speed_m_s=str(planned))
    row.update({f"peak_torque_over_limit_{i}": str(0.1 * (i + 1)) for i in range(6)})
    return row


def test_throw_summary_counts_and_medians():
    rows = [
        _row(1, "thrown", 0.02),
        _row(2, "thrown", 0.04),
        _row(3, "throw_missed", 0.3),
        _row(4, "dropped", None),
    ]
    s = throw_summary(rows)
    assert s["verdicts"] == {"thrown": 2, "throw_missed": 1, "dropped": 1}
    assert s["throw_error_m"] == {"median": 0.04, "max": 0.3, "n": 3}
    assert s["release_speed_error"]["median"] == pytest.approx(5.0 / 5.1 - 1.0)
    assert s["peak_torque_over_limit_max"] == pytest.approx(0.6)
    assert [m["test"] for m in s["missed"]] == ["3", "4"]
    assert "2 / 4 thrown" in format_throw_summary(s)


def test_the_band_counts_a_throw_not_down_as_infinitely_far():
    rows = [
        {"distance_m": d, "throw_error_m": e}
        for d, errors in (
            (1.0, (0.02, 0.03, 0.5)),
            (2.0, (0.05, 0.2, 0.08)),
            (3.0, (0.02, None, None)),
            (4.0, (0.01, 0.01, 0.01)),
        )
        for e in errors
    ]
    # 3 m's median is a throw that did not come down (not its 2 cm): 1-2 m is the longest run.
    assert median_errors(rows)[3.0] == float("inf")
    assert band_within(rows) == (1.0, 2.0)


def test_the_band_is_the_longest_run_of_distances_under_10_cm():
    """The study states where the median error stays under 10 cm even when the nearest
    distance does not (1 m throws, slow, are the least accurate): the longest run, of equal
    ones the nearest; a throw that did not come down counts as infinitely far."""
    medians = {1.0: 0.15, 2.0: 0.07, 3.0: 0.03, 4.0: 0.02, 5.0: 0.4, 6.0: 0.05}
    rows = [
        {"distance_m": d, "throw_error_m": e}
        for d, m in medians.items()
        for e in (m - 0.01, m, None if d == 5.0 else m + 0.5)
    ]
    assert median_errors(rows) == pytest.approx(medians)
    assert band_within(rows) == (2.0, 4.0)
    rows_tie = [{"distance_m": d, "throw_error_m": e} for d, e in ((1, 0.01), (2, 0.5), (3, 0.01))]
    assert band_within(rows_tie) == (1, 1)
    assert band_within([{"distance_m": 1.0, "throw_error_m": None}]) is None


def test_the_release_residuals_fit_recovers_a_line_over_the_speed():
    """throw_study.release_residual: rows made from a + b s (and a throw that did not leave the
    hand, skipped) give back a and b with no rms; one throw, or one speed, gives no fit."""
    a, b = np.array([0.004, -0.05, 0.07]), np.array([-0.016, 0.007, 0.002])

    def row(s, r):
        out = {"throw_planned_speed_m_s": s}
        out.update(
            {f"throw_release_residual_{k}": r[k] if r is not None else None for k in range(3)}
        )
        return out

    rows = [row(s, a + b * s) for s in (3.8, 4.9, 5.4, 6.2)] + [row(None, None)]
    fit_a, fit_b, rms, n, left_out = release_residual(rows)
    np.testing.assert_allclose(fit_a, a, atol=1e-12)
    np.testing.assert_allclose(fit_b, b, atol=1e-12)
    assert max(rms) < 1e-12 and n == 4 and left_out == []
    assert release_residual(rows[:1]) is None
    assert release_residual([row(5.0, a), row(5.0, a)]) is None


def test_the_residuals_fit_leaves_out_a_release_on_another_branch():
    """Eight throws on a line with a little scatter and one far off it (a release on another
    branch, as test 5 of the practice set): the fit leaves that one out and recovers the line;
    the negative control, the plain least squares over all nine, is pulled off it."""
    rng = np.random.default_rng(0)
    a, b = np.array([0.03, -0.08, 0.02]), np.array([-0.02, 0.013, 0.01])
    speeds = np.linspace(3.8, 6.3, 9)
    residuals = [a + b * s + rng.normal(0.0, 0.001, 3) for s in speeds]
    residuals[3] = residuals[3] + np.array([0.0, -0.1, -0.2])
    rows = [
        {"distance_m": 2.0 + 0.25 * i, "height_m": 0.0, "throw_planned_speed_m_s": s}
        | {f"throw_release_residual_{k}": r[k] for k in range(3)}
        for i, (s, r) in enumerate(zip(speeds, residuals))
    ]
    fit_a, fit_b, rms, n, left_out = release_residual(rows)
    assert left_out == [(2.75, 0.0)] and n == 8
    np.testing.assert_allclose(fit_b, b, atol=0.002)
    assert max(rms) < 0.002
    A = np.column_stack([np.ones_like(speeds), speeds])
    (_, plain_b), *_ = np.linalg.lstsq(A, np.array(residuals), rcond=None)
    assert np.abs(plain_b - b).max() > 0.005


@pytest.mark.parametrize("cycle", range(5))
def test_partner_throws_cross_the_plane_at_their_aim(cycle):
    p0, v0, aim, speed = partner_throw(3, cycle, PARTNER_HAND_M, 5.2, 0.2)
    assert abs(speed - 5.2) <= 0.2 and np.linalg.norm(v0) == pytest.approx(speed)
    crossing = plane_crossing(p0, v0)  # catchbot.ballistics, the vacuum's
    assert np.allclose(crossing.p_WBall[[0, 2]], aim, atol=1e-9)
    assert 0.0 <= aim[0] <= 0.4 and 0.0 <= aim[1] <= 0.35
    again = partner_throw(3, cycle, PARTNER_HAND_M, 5.2, 0.2)
    assert np.array_equal(again[1], v0)  # the same seed and cycle, the same throw


def test_longest_run_counts_the_cycles_kept_up_in_a_row():
    def cycle(kept):
        return RallyCycle(0, [0, 0, 0], 5.2, [0, 0], "thrown", 0.1, None, kept, kept, 1.0)

    kept = [True, True, False, True, True, True, False]
    assert longest_run([cycle(k) for k in kept]) == 3
    assert longest_run([]) == 0


@pytest.mark.parametrize(
    "argv, words",
    [
        (["throw-study", "--distances", "0.1"], "--distances"),
        (["throw-study", "--heights", "3"], "--heights"),
        (["throw-study", "--workers", "0"], "--workers"),
        (["throw-study", "--resume", "--overwrite"], "not allowed with"),
        (["rally", "--cycles", "0"], "--cycles"),
        (["rally", "--spread", "9"], "--spread"),
        (["rally", "--seed", "-1"], "random_seed"),
    ],
)
def test_bad_study_input_is_one_line_and_exit_2(argv, words):
    status, out, err = run(argv)
    assert status == 2 and words in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_the_grids_table_says_where_the_balls_went():
    """The catch-rate row names the bin only for balls that went there: a grid thrown back
    lists its throw verdicts; a grid of drops reads as before (negative control)."""
    dropped = {"throws": 30, "caught": 30, "in_bin": 30, "verdicts": {"caught": 30}}
    thrown = {
        "throws": 30,
        "caught": 30,
        "in_bin": 0,
        "verdicts": {"thrown": 25, "throw_missed": 5},
    }
    assert catch_rate_cell(dropped) == "30 / 30 caught, in the bin"
    assert catch_rate_cell(thrown) == "30 / 30 caught, 0 in the bin (5 throw_missed, 25 thrown)"


def test_the_rallys_summary_counts_the_throws_and_their_errors():
    def cycle(verdict, error, kept):
        return RallyCycle(0, [0, 0, 0], 5.2, [0, 0], verdict, error, None, kept, kept, 1.0)

    cycles = [cycle("thrown", 0.10, True), cycle("thrown", 0.12, True)]
    cycles += [cycle("throw_missed", 0.40, False), cycle("dropped", None, False)]
    last = format_rally(cycles).splitlines()[-1]
    assert "2 / 4 cycles kept up" in last and "2 / 4 thrown" in last
    assert "median 12.0 cm, max 40.0 cm" in last  # of the three that came down
    assert format_rally([cycle("dropped", None, False)]).endswith("no throw came down")


def test_the_throw_study_is_a_batch_whose_throws_know_their_targets(tmp_path, monkeypatch):
    """One target simulated for real; then, without simulating, the batch engine's rules: a
    resume keeps it (its row's throw_to is its throw's), a resume with another target is
    refused (the throw-back target is part of a throw), and so is a second run unless it
    overwrites."""
    import concurrent.futures

    import yaml

    import catchbot.batch.runner as runner
    from catchbot.batch import BatchError
    from catchbot.scenario import load_scenario
    from catchbot.throw_study import run_throw_study

    out = tmp_path / "study"
    scenario = load_scenario()
    (row,) = run_throw_study(scenario, out, (3.0,), (0.14,), workers=1, progress=False)
    assert (row["distance_m"], row["height_m"]) == (3.0, 0.14)
    assert row["verdict"] in ("thrown", "throw_missed") and row["throw_error_m"] < 0.5
    recorded = yaml.safe_load((out / "throws.yaml").read_text())["throws"]
    assert recorded[0]["throw_to"] == [0.2, 3.0, 0.14]

    def not_again(*_):
        raise AssertionError("a resume ran a throw it had")

    monkeypatch.setattr(runner, "run_one", not_again)
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        (again,) = run_throw_study(
            scenario, out, (3.0,), (0.14,), resume=True, executor=pool, progress=False
        )
    assert again == row
    with pytest.raises(BatchError, match="throw-back target"):
        run_throw_study(scenario, out, (4.0,), (0.14,), resume=True, progress=False)
    with pytest.raises(BatchError, match="already holds a batch"):
        run_throw_study(scenario, out, (3.0,), (0.14,), overwrite=False, progress=False)


def test_a_rallys_folder_is_checked_before_it_runs_and_saved_cycle_by_cycle(tmp_path, monkeypatch):
    """Without simulating (run_rally replaced): rally.json written after every cycle, so a run
    stopped part-way keeps the cycles done; a second run into the folder refused unless it
    overwrites; an unwritable --out refused before any cycle."""
    import json

    import catchbot.rally as rally

    def fake_rally(scenario, cycles, seed, speed, spread, on_cycle=None, done=()):
        done = []
        for k in range(cycles):
            done.append(
                RallyCycle(
                    k + 1, [0, 0, 0], speed, [0, 0], "thrown", 0.1, [0, 3, 0], True, True, 1.0
                )
            )
            on_cycle(list(done))
            if k == 1:
                saved = json.loads((tmp_path / "r" / "rally.json").read_text())
                assert len(saved["cycles"]) == 2  # the cycles so far, on disk
        return done

    monkeypatch.setattr(rally, "run_rally", fake_rally)
    status, _, err = run(["rally", "--cycles", "3", "--out", str(tmp_path / "r")])
    assert status == 0, err
    assert len(json.loads((tmp_path / "r" / "rally.json").read_text())["cycles"]) == 3
    status, _, err = run(["rally", "--cycles", "2", "--out", str(tmp_path / "r")])
    assert status == 2 and "already holds a rally" in err and len(err.strip().splitlines()) == 1
    status, _, err = run(["rally", "--cycles", "2", "--resume"])
    assert status == 2 and "--resume needs --out" in err
    status, _, _ = run(["rally", "--cycles", "2", "--out", str(tmp_path / "r"), "--overwrite"])
    assert status == 0
    assert len(json.loads((tmp_path / "r" / "rally.json").read_text())["cycles"]) == 2
    (tmp_path / "file").write_text("")
    status, _, err = run(["rally", "--cycles", "2", "--out", str(tmp_path / "file" / "r")])
    assert status == 2 and "Traceback" not in err


def test_a_stopped_rally_resumed_is_the_rally_run_at_once(tmp_path, monkeypatch):
    """catchbot rally --resume: a rally stopped after 2 cycles and resumed to 4 writes the same
    rally.json as one run to 4 at once (the catch replaced by a deterministic stand-in whose
    landing depends on the partner's throw, so a resume that drew the wrong throws or started
    from the wrong point would differ); a resume with another seed, speed or scenario, or of
    a rally.json written without them, is refused, naming what differs."""
    import json
    from types import SimpleNamespace

    import catchbot.rally as rally

    calls = []

    def stand_in(scenario, throw):
        calls.append(throw.p_WBall)
        p, v = np.asarray(throw.p_WBall), np.asarray(throw.v_WBall)
        landing = [float(PARTNER_HAND_M[0] + 0.1 * v[0]), float(p[1] + 0.01), 0.14]
        error = float(np.linalg.norm(np.subtract(landing, PARTNER_HAND_M)))
        result = SimpleNamespace(
            verdict="thrown", throw_error_m=error, throw_landing_m=landing, caught=True
        )
        result.wall_time_s = 0.0
        return SimpleNamespace(result=result)

    monkeypatch.setattr(rally, "run_catch", stand_in)

    def saved(folder):
        return json.loads((tmp_path / folder / "rally.json").read_text())

    assert run(["rally", "--cycles", "4", "--out", str(tmp_path / "once")])[0] == 0
    assert run(["rally", "--cycles", "2", "--out", str(tmp_path / "split")])[0] == 0
    calls.clear()
    status, _, err = run(["rally", "--cycles", "4", "--out", str(tmp_path / "split"), "--resume"])
    assert status == 0, err
    assert len(calls) == 2  # only the two cycles it did not have
    assert saved("split") == saved("once")
    assert len({tuple(c["p_WBall0"]) for c in saved("once")["cycles"]}) == 4
    for extra, what in (
        (["--seed", "1"], "seed"),
        (["--speed", "5.0"], "speed_m_s"),
        (["--set", "{plan: {hold_s: 0.3}}"], "the scenario"),
    ):
        args = ["rally", "--cycles", "5", "--out", str(tmp_path / "split"), "--resume", *extra]
        status, _, err = run(args)
        assert status == 2 and what in err and len(err.strip().splitlines()) == 1, err
    status, _, err = run(["rally", "--cycles", "3", "--out", str(tmp_path / "split"), "--resume"])
    assert status == 2 and "more than --cycles 3" in err
    assert len(saved("split")["cycles"]) == 4  # nothing written is lost
    record = saved("split")
    del record["spread_m_s"]
    (tmp_path / "split" / "rally.json").write_text(json.dumps(record))
    status, _, err = run(["rally", "--cycles", "5", "--out", str(tmp_path / "split"), "--resume"])
    assert status == 2 and "no spread_m_s" in err


def test_the_studys_page_counts_the_throws_and_names_the_band(tmp_path):
    """write_throw_study: the table's line counts the throws thrown and names the distances
    where the median error is under 10 cm; a throw not down is '-' and starred."""
    from catchbot.throw_study import COLUMNS, write_throw_study

    def row(d, h, verdict, error):
        r = dict.fromkeys(COLUMNS)
        r.update(distance_m=d, height_m=h, verdict=verdict, throw_error_m=error)
        return r

    rows = [
        row(1.0, 0.0, "thrown", 0.02),
        row(1.0, 0.45, "throw_missed", 0.3),
        row(2.0, 0.0, "thrown", 0.05),
        row(2.0, 0.45, "throw_missed", None),
    ]
    table = write_throw_study(rows, tmp_path)
    assert "2 of 4 thrown" in table
    assert "1 m 16.0 cm, 2 m none down" in table  # (the median of two: their mean)
    assert "under 10 cm at no distance studied" in table
    assert "| 2 | 5.0 cm | - * |" in table
    assert (tmp_path / "throw_study.png").exists() and (tmp_path / "throw_study.csv").exists()
