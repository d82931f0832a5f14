# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 03 The grid and its table
#
# The thesis's 30 throws (chapter 6): targets x in {0, 0.1, 0.2, 0.3, 0.4} m and heights
# h in {0, 0.07, ..., 0.35} m on the catch plane, test number 6 i + j + 1. They run in
# parallel with `run_batch` (a local process pool, one process per core), each result
# appended to `results.csv` as it finishes; `write_report` then writes `summary.json`,
# `report.md` and the figures, and returns the table that sets catchbot's figures beside
# the thesis's (section 6.3).
#
# In quick mode (`CATCHBOT_NOTEBOOK_QUICK=1`, as the tests run it) only the first two
# throws run, on one worker: the same steps on a tenth of the work, so the table's
# figures are not the grid's.

# %%
import os

import numpy as np
from IPython.display import Image, Markdown, display

from catchbot.notebook import setup, show_table

QUICK, OUT, REPO = setup("03_grid")

# %%
import time

from catchbot.batch import grid_throws, run_batch
from catchbot.report import write_report
from catchbot.scenario import load_scenario

scenario = load_scenario()
throws = grid_throws()
workers = os.cpu_count() or 1
if QUICK:
    throws, workers = throws[:2], 1
out_dir = OUT / "grid"
print(f"{len(throws)} throws on {workers} worker(s), results in {out_dir}")
show_table(
    ["test", "target (x, h) m", "p_WBall0 (m)", "v_WBall0 (m/s)"],
    [
        [t.test, t.throw.target, np.round(t.throw.p_WBall, 3), np.round(t.throw.v_WBall, 3)]
        for t in throws
    ],
)

# %%
start = time.perf_counter()
rows = run_batch(throws, scenario, out_dir, workers=workers, progress=False)
wall = time.perf_counter() - start
print(f"{len(rows)} throws in {wall:.1f} s of wall time")
summary = write_report(rows, out_dir, scenario, wall_time_s=wall, workers=workers)
print("verdicts:", summary["verdicts"])
for error in summary["errors"]:
    print(f"test {error['test']}: {error['error']}")

# %% [markdown]
# ## The table: catchbot beside the thesis

# %%
display(Markdown(summary["table_markdown"]))

# %% [markdown]
# Per throw (from `results.csv`):

# %%
COLUMNS = {  # results.csv's columns: their headers and formats
    "max_position_error_mm": ("max pos. err. (mm)", ".1f"),
    "mean_position_error_mm": ("mean pos. err. (mm)", ".2f"),
    "max_orientation_error_deg": ("max orient. err. (deg)", ".2f"),
    "catch_orientation_shortfall_deg": ("catch shortfall (deg)", ".1f"),
    "wall_time_s": ("wall (s)", ".1f"),
}


def cell(row, key, fmt):
    value = row.get(key)
    return format(float(value), fmt) if value not in (None, "", "None") else "-"


show_table(
    ["test", "target x", "target h", "verdict", *(header for header, _ in COLUMNS.values())],
    [
        [r["test"], r["target_x"], r["target_h"], r["verdict"]]
        + [cell(r, key, fmt) for key, (_, fmt) in COLUMNS.items()]
        for r in rows
    ],
)

# %% [markdown]
# ## Figures
#
# Position and orientation errors per test (cf. Figs. 6.21 and 6.22), peak torques, and
# the throws on the catch plane by verdict.

# %%
for name in (
    "position_error_per_test.png",
    "orientation_error_per_test.png",
    "peak_torques.png",
    "verdict_map.png",
):
    display(Image(filename=str(out_dir / name)))
print("files:", sorted(p.name for p in out_dir.iterdir()))
