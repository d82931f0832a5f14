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
# # 05 Where can it catch? A map of the catchable region
#
# `catchbot region` throws thousands of balls from a stated distribution (launched 2-4 m in
# front of the shoulder, up to 1 m to either side, from the hip to above the head, at
# 3-9 m/s, aimed past the arm's reach on every side) and records each verdict in
# `region.csv`. This notebook loads such a map and shows it: the catch rate over where
# the ball crosses the catch plane, over the launch point, over speed and elevation, and
# where the failures are by verdict.
#
# It loads `catchbot_out/region/` (made by `catchbot region`, e.g. `catchbot region
# --scenario Camera --throws 1000`) when it is there, and otherwise the map the README
# shows, shipped in `docs/region_path_thesis_speed_lead0/` (2,000 throws at the thesis's
# 5.2 m/s, the catch point on the path: `catchbot region --scenario Camera --speed-range
# 5.2 5.2 --catch-point path --throws 2000`, about 1.5 h on two cores). In quick mode, as
# the tests run it, it runs a map of 4 throws instead.

# %%
from IPython.display import Image, display

from catchbot.notebook import setup, show_table

QUICK, OUT, REPO = setup("05_region")

# %%
import csv
import json

from catchbot.batch import run_batch
from catchbot.region import RegionMap, region_rows, region_throws, write_region
from catchbot.scenario import load_scenario

made = REPO / "catchbot_out" / "region"
if QUICK:  # a small map of its own
    folder = OUT / "region"
    throws = region_throws(4, seed=0)
    rows = run_batch(throws, load_scenario(), folder, workers=1, progress=False)
    write_region(region_rows(rows, throws, k=0.0), folder)
elif (made / "region.csv").exists():
    folder = made
else:
    folder = REPO / "docs" / "region_path_thesis_speed_lead0"
# (A shipped map keeps verdicts.csv, region.csv's columns that the maps need.)
table = next(folder / name for name in ("region.csv", "verdicts.csv") if (folder / name).exists())
with table.open() as f:
    region = RegionMap(list(csv.DictReader(f)))
summary = json.loads((folder / "summary.json").read_text())
print(f"map in {folder}")
numbers = {
    "throws": summary["throws"],
    "caught": summary["caught"],
    "catch rate": f"{summary['catch_rate']:.2f}",
    "area at >= 95 % (m^2)": f"{summary['area_m2_at_95']:.2f}",
    "+ cells of < 5 throws at >= 95 % (m^2)": f"{region.area_m2(too_few=True):.2f}",
    "verdicts": summary["verdicts"],
}
show_table(list(numbers), [list(numbers.values())])

# %% [markdown]
# ## The catch rate where the ball crosses the catch plane
#
# 0.1 m cells with 5 or more throws (faded: fewer, whose rate the area does not count); the
# dashed box is the thesis's 0.4 x 0.35 m window.

# %%
from catchbot.plots import plot_region

for path in plot_region(region, OUT):
    display(Image(filename=str(path)))

# %% [markdown]
# ## The cells, as numbers
#
# The best-covered cells of the plane (x, h at the cell's lower corner), their throws and
# their catch rate.

# %%
cells = sorted(region.cells().items(), key=lambda item: -item[1][0])[:12]
show_table(
    ["cell x (m)", "cell h (m)", "throws", "caught", "rate"],
    [
        [f"{i * region.cell_m:.1f}", f"{j * region.cell_m:.1f}", n, c, f"{c / n:.2f}"]
        for (i, j), (n, c) in cells
    ],
)
