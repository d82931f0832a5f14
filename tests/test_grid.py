"""The thesis's experiment (chapter 6): throws on the catch-plane grid, caught and binned. The
Thesis scenario (its set-up, method and ranges) with tracking errors no worse than the thesis's;
the defaults (the physical catch) with the ball meeting the hand, never the arm."""

import pytest

from catchbot.batch import grid_throws, run_batch
from catchbot.report import summarize
from catchbot.scenario import load_scenario

THESIS = {
    "max_position_error_mm": 13.6,
    "max_position_error_before_catch_mm": 8.4,
    "mean_position_error_mm": 3.5,
    "max_orientation_error_deg": 4.3,
    "mean_orientation_error_deg": 0.3,
}
HAND = {"palm", "index", "middle", "ring", "little", "thumb"}


def _check(summary, n):
    assert summary["caught"] == n and summary["in_bin"] == n, summary["verdicts"]


def _check_thesis_errors(summary):
    for key, bound in THESIS.items():
        assert summary[key] <= bound, (key, summary[key], bound)


def _check_hand_first(rows, min_clearance_mm):
    for r in rows:
        assert r["first_touch"] in HAND and r["arm_touch_s"] in ("", None), r["test"]
        assert float(r["catch_clearance_mm"]) >= min_clearance_mm, r["test"]


CORNERS_AND_CENTRE = (1, 6, 15, 25, 30)


def test_corners_and_centre_of_the_grid(tmp_path):
    """Tests 1, 6, 15, 25 and 30 of Fig. 6.21, the defaults: caught, the ball's first touch the
    hand's, its planned path clear of the arm."""
    throws = [t for t in grid_throws() if t.test in CORNERS_AND_CENTRE]
    scenario = load_scenario()
    rows = run_batch(throws, scenario, tmp_path, progress=False)
    assert [int(r["test"]) for r in rows] == list(CORNERS_AND_CENTRE)
    _check(summarize(rows), 5)
    _check_hand_first(rows, 1e3 * scenario.plan.min_clearance_m)


def test_corners_and_centre_of_the_grid_the_thesis_way(tmp_path):
    """The same throws in the Thesis scenario: caught, errors within the thesis's."""
    throws = [t for t in grid_throws() if t.test in CORNERS_AND_CENTRE]
    rows = run_batch(throws, load_scenario("Thesis"), tmp_path, progress=False)
    summary = summarize(rows)
    _check(summary, 5)
    _check_thesis_errors(summary)


@pytest.mark.slow
def test_the_thesis_grid_30_of_30(tmp_path):
    scenario = load_scenario()
    rows = run_batch(grid_throws(), scenario, tmp_path / "defaults", progress=False)
    _check(summarize(rows), 30)
    _check_hand_first(rows, 1e3 * scenario.plan.min_clearance_m)
    rows = run_batch(grid_throws(), load_scenario("Thesis"), tmp_path / "thesis", progress=False)
    summary = summarize(rows)
    # Every ball held and binned (the thesis's 30 / 30), some after meeting the forearm first:
    # those are hit_arm (tests/test_verdicts.py), not caught.
    assert all(r["held_from_s"] not in ("", None) and r["in_bin"] == "True" for r in rows)
    assert set(summary["verdicts"]) <= {"caught", "hit_arm"}, summary["verdicts"]
    _check_thesis_errors(summary)


def test_the_same_batch_runs_on_a_dask_cluster(tmp_path):
    """run_batch takes any concurrent.futures.Executor: here a local dask.distributed
    cluster's, as a cluster engine would provide (the discrete plant: the executor is what is
    tested; the default plant's catches are test_corners_and_centre_of_the_grid's)."""
    distributed = pytest.importorskip("dask.distributed")
    throws = [t for t in grid_throws() if t.test in (15, 16)]
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        rows = run_batch(
            throws,
            load_scenario("Discrete"),
            tmp_path,
            executor=client.get_executor(),
            progress=False,
        )
    assert sorted(int(r["test"]) for r in rows) == [15, 16]
    assert all(r["caught"] == "True" for r in rows)
