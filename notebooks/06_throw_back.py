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
# # 06 Throwing the ball back
#
# The thesis's last experiment (section 7.2): the arm catches the grid's centre throw and,
# instead of dropping it in the bin, throws it back to where it was thrown from
# (`--scenario ThrowBack`, docs/throw.md):
#
# 1. the release state the planner asks for (`plan_release`: the velocity at the elevation of
#    least speed that comes down through the target);
# 2. one catch and throw (`run_catch`), its summary, and the ball's path against the palm's;
# 3. the throw study: the landing error against the target's distance and height
#    (`catchbot throw-study`; in quick mode two targets only).

# %%
import numpy as np

from catchbot.notebook import setup, show, show_table

QUICK, OUT, REPO = setup("06_throw_back")

# %%
import matplotlib.pyplot as plt

from catchbot.cli import format_result
from catchbot.experiment import Throw, run_catch, throw_target
from catchbot.scenario import load_scenario
from catchbot.throw_study import run_throw_study, write_throw_study
from catchbot.throwing.release import least_speed_elevation_deg, plan_release

scenario = load_scenario("ThrowBack")
throw = Throw.at_target(0.2, 0.14)
target = throw_target(scenario, throw)
print("throw back to (m, W):", np.round(target, 3))

# %% [markdown]
# ## 1. The release state
#
# From a release point below and in front of the shoulder (the swing's, found by the planner
# for each target), the velocity that brings the ball down through the target at the elevation
# that needs the least speed (`least_speed_elevation_deg`, the planner's default rule), and,
# for comparison, at 45 deg.

# %%
p_release = [0.0, 0.47, -0.36]
for elevation in (least_speed_elevation_deg(p_release, target), 45.0):
    release = plan_release(p_release, target, elevation)
    print(
        f"at {elevation:.1f} deg: release speed {release.speed:.3f} m/s, velocity "
        f"{np.round(release.v_WRelease, 3)} m/s, flight {release.flight_time_s:.3f} s, "
        f"landing {np.round(release.p_WLanding, 4)} m"
    )

# %% [markdown]
# ## 2. One catch and throw

# %%
run = run_catch(scenario, throw)
result = run.result
print(format_result(result))

# %%
fig, ax = plt.subplots(figsize=(7, 4))
ax.plot(run.p_WBall[:, 1], run.p_WBall[:, 2], label="ball")
ax.plot(run.p_WPalm[:, 1], run.p_WPalm[:, 2], label="palm")
ax.plot(target[1], target[2], "k+", markersize=14, label="target (the launch point)")
if result.throw_landing_m is not None:
    ax.plot(result.throw_landing_m[1], result.throw_landing_m[2], "rx", label="came down")
ax.set_xlabel("y_W (m)")
ax.set_ylabel("z_W (m)")
ax.set_title("The ball caught and thrown back (side view)")
ax.legend()
show(fig)

# %% [markdown]
# ## 3. The throw study

# %%
STUDY = OUT / "throw_study"  # a batch folder (catchbot.batch): results.csv as throws finish
if QUICK:
    rows = run_throw_study(scenario, STUDY, distances=(2.0, 3.0), heights=(0.14,))
else:
    rows = run_throw_study(scenario, STUDY, workers=2)
print(write_throw_study(rows, STUDY))
show_table(
    ["distance (m)", "height (m)", "verdict", "error (cm)"],
    [
        [
            f"{r['distance_m']:g}",
            f"{r['height_m']:+.2f}",
            r["verdict"],
            f"{100 * r['throw_error_m']:.1f}" if r["throw_error_m"] is not None else "-",
        ]
        for r in rows
    ],
)

# %%
from IPython.display import Image, display

display(Image(filename=str(STUDY / "throw_study.png")))
