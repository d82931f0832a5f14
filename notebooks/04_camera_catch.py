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
# # 04 A catch seen by a camera, in air
#
# The thesis measures the ball once, exactly, at the throw, in a vacuum. Here the ball flies
# in air (quadratic drag, `catchbot.drag`) and a camera reports its position only: at
# 100 Hz, 30 ms late, with 5 mm of noise per axis (`--scenario Camera`). A Kalman filter
# that knows the drag (`catchbot.estimation`) turns the measurements into the ball's
# state and its covariance; the arm plans once the predicted catch point is sure to
# 20 mm and re-plans whenever it moves by more than 5 mm.
#
# 1. the filter alone on a recorded noisy flight: its errors against the truth (the drag
#    flight solved without a time step) inside its own 3-sigma bounds, and what the
#    vacuum model's filter gets wrong;
# 2. one catch in the Drake diagram (`run_catch`): the predictions the arm followed, and
#    their error against the time left to the catch.

# %%
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Image, display

from catchbot.notebook import setup, show

QUICK, OUT, REPO = setup("04_camera_catch")

# %%
from catchbot.ballistics import thesis_throw
from catchbot.contact import BALL_RADIUS
from catchbot.drag import DragConfig
from catchbot.estimation import FlightModel, noisy_flight, predicted_crossing, track

MASS = 0.12  # kg, sdf/ball.sdf
air = DragConfig(enabled=True)
p0, v0 = thesis_throw(0.2, 0.14)
times, z, truth, v_truth, t_cross, p_cross = noisy_flight(
    p0, v0, MASS, BALL_RADIUS, air, seed=3, sigma=0.005, rate_hz=100.0, lead_s=0.05
)
models = {"drag": FlightModel(k=air.k(MASS, BALL_RADIUS)), "vacuum": FlightModel(k=0.0)}
beliefs = {name: track(times, z, 0.005, model) for name, model in models.items()}
print(
    f"{len(times)} measurements; the ball crosses the plane at {t_cross:.3f} s, "
    f"at {np.round(p_cross, 4)} m"
)

# %% [markdown]
# ## The filter converging
#
# Position and velocity errors of the drag-aware filter (per axis) against the true
# flight, with the filter's own 3-sigma bounds: the errors stay inside them and shrink
# as measurements come in.

# %%
est = beliefs["drag"]
t_est = np.array([b.t for b in est])
index = np.searchsorted(times, t_est)
fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
for ax, part, true, unit in (
    (axes[0], slice(0, 3), truth, "mm"),
    (axes[1], slice(3, 6), v_truth, "mm/s"),
):
    for k, name in enumerate("xyz"):
        err = np.array([b.x[part][k] for b in est]) - true[index, k]
        sigma = np.sqrt([b.P[part, part][k, k] for b in est])
        (line,) = ax.plot(t_est, 1e3 * err, lw=1, label=f"{name} error")
        ax.plot(t_est, 3e3 * sigma, color=line.get_color(), ls=":", lw=0.8)
        ax.plot(t_est, -3e3 * sigma, color=line.get_color(), ls=":", lw=0.8)
    ax.set_ylabel(f"error ({unit})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
axes[0].set_ylim(-20, 20)
axes[1].set_ylim(-600, 600)
axes[1].set_xlabel("time (s)")
axes[0].set_title("The drag filter's errors and its 3-sigma bounds (dotted)")
show(fig)

# %% [markdown]
# ## What the drag term buys
#
# The crossing each filter predicts after each measurement, against the true crossing.
# Without the drag term the filter believes in a parabola: it predicts the ball higher
# and earlier than it arrives (in all, 2.8 cm and 5.5 ms for this throw), by less as the
# flight left to predict shrinks. One flight is one draw of the noise; over 20 seeds
# `python benchmarks/air_and_camera.py` prints how far off each filter is 0.3 s ahead.

# %%
fig, ax = plt.subplots(figsize=(8, 4))
for name, model in models.items():
    errors = [
        1e3 * np.linalg.norm(predicted_crossing(b, model, 0.35)[1] - p_cross)
        for b in beliefs[name][3:]
    ]
    ax.semilogy(t_cross - t_est[3:], errors, lw=1.2, label=f"{name} model")
ax.axhline(10.0, color="r", ls=":", lw=0.8, label="10 mm")
ax.invert_xaxis()
ax.set(xlabel="time left to the crossing (s)", ylabel="predicted crossing error (mm)")
ax.grid(alpha=0.3, which="both")
ax.legend(fontsize=8)
show(fig)

# %% [markdown]
# ## One catch in the diagram
#
# The same kind of throw in the Drake diagram: `BallCamera` -> `BallFilter` ->
# `CatchTrajectorySource` (re-planning) -> the plant, with air drag on the ball (its
# floating joint's damping, `JointDampingDrag`). The run reports how many re-plans the
# arm made, and how far the prediction was off 0.5, 0.3 and 0.1 s before the contact.

# %%
from catchbot.experiment import Throw, run_catch
from catchbot.plots import plot_prediction_error
from catchbot.scenario import load_scenario

scenario = load_scenario("Camera")
run = run_catch(scenario, Throw.at_target(0.2, 0.14))
r = run.result
print(
    f"verdict {r.verdict}, first touch {r.first_touch}, {r.replans} re-plans, "
    f"{r.wall_time_s:.1f} s of wall time"
)
lead_errors = {k: round(v, 1) for k, v in r.prediction_error_by_lead_mm.items()}
print("prediction error by lead (mm):", lead_errors)
print(f"the last plan's catch point was {r.catch_prediction_error_mm:.1f} mm from the ball then")
path = plot_prediction_error(run, OUT / "prediction_error.png")
display(Image(filename=str(path)))

# %% [markdown]
# Where on the catch plane the filter put the catch, prediction by prediction (the
# colour is the time it was made), against where the ball crossed; the first one handed
# on is the one whose deviation fell under 20 mm.

# %%
points = np.array([c.p_W for c in run.predictions])
made = np.array([c.made_at for c in run.predictions])
fig, ax = plt.subplots(figsize=(6, 5))
sc = ax.scatter(1e3 * points[:, 0], 1e3 * points[:, 2], c=made, s=12, cmap="viridis")
crossed = 1e3 * np.asarray(run.crossing[1])  # mm
ax.plot(crossed[0], crossed[2], "r+", ms=14, mew=2, label="where the ball crossed")
fig.colorbar(sc, label="made at (s)")
ax.set(xlabel="x_W (mm)", ylabel="z_W (mm)", aspect="equal")
ax.set_title("The filter's predicted catch points")
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
show(fig)
