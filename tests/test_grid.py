"""The thesis's experiment (chapter 6): throws on the catch-plane grid, caught and binned, with
tracking errors no worse than the thesis's."""

import pytest

from catchbot.batch import grid_throws, run_batch
from catchbot.report import summarize
from catchbot.scenario import load_scenario

THESIS = {"max_position_error_mm": 13.6, "max_position_error_before_catch_mm": 8.4,
          "mean_position_error_mm": 3.5, "max_orientation_error_deg": 4.3,
          "mean_orientation_error_deg": 0.3}


def _check(summary, n):
    assert summary["caught"] == n and summary["in_bin"] == n, summary["verdicts"]
    for key, bound in THESIS.items():
        assert summary[key] <= bound, (key, summary[key], bound)


def test_corners_and_centre_of_the_grid(tmp_path):
    """Tests 1, 6, 15, 25 and 30 of Fig. 6.21: the corners of the grid and its centre."""
    throws = [t for t in grid_throws() if t.test in (1, 6, 15, 25, 30)]
    rows = run_batch(throws, load_scenario(), tmp_path, progress=False)
    assert [int(r["test"]) for r in rows] == [1, 6, 15, 25, 30]
    _check(summarize(rows), 5)


@pytest.mark.slow
def test_the_thesis_grid_30_of_30(tmp_path):
    rows = run_batch(grid_throws(), load_scenario(), tmp_path, progress=False)
    _check(summarize(rows), 30)


def test_the_same_batch_runs_on_a_dask_cluster(tmp_path):
    """run_batch takes any concurrent.futures.Executor: here a local dask.distributed
    cluster's, as a cluster engine would provide."""
    distributed = pytest.importorskip("dask.distributed")
    throws = [t for t in grid_throws() if t.test in (15, 16)]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        rows = run_batch(throws, load_scenario(), tmp_path, executor=client.get_executor(),
                         progress=False)
    assert sorted(int(r["test"]) for r in rows) == [15, 16]
    assert all(r["caught"] == "True" for r in rows)
