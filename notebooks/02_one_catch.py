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
# # 02 One catch, step by step
#
# The thesis's throw to the target (0.2, 0.14) m on the catch plane, followed through
# catchbot's pieces:
#
# 1. the throw (`Throw.at_target`: 5.2 m/s at 45 deg, crossing the plane y_W = 0.35 m at
#    x = 0.2, z = 0.14 at the height it was thrown from);
# 2. the predicted catch (`plane_crossing`: the ballistic path meets the plane);
# 3. the plan (`plan_catch`): cubics in the six task components (ZXZ Euler angles and
#    palm position, in T) to the catch pose, a hold, the move to the drop pose; and the
#    joint path the IK makes of it;
# 4. the Drake diagram (`build_catch_diagram`): its systems and how they are connected;
# 5. the simulation, first by hand (Simulator on the built diagram), then with
#    `run_catch`, which does the same in one call, and the result;
# 6. the figures of the run (`plot_catch`, like the thesis's Figs. 6.15-6.20) and the
#    ball's path against the palm's.

# %%

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Image, display

from catchbot.notebook import setup, show, show_table

QUICK, OUT, REPO = setup("02_one_catch")

# %%
import math
import time

from catchbot.ballistics import plane_crossing
from catchbot.clearance import ArmClearance
from catchbot.cli import format_result
from catchbot.diagram import build_catch_diagram
from catchbot.experiment import Throw, duration_for, run_catch
from catchbot.kinematics import JOINT_NAMES, Q_HOME, R_W_T, anatomical_angles, pose_to_task
from catchbot.measurement import measure
from catchbot.metrics import palm_poses
from catchbot.planning import catch_pose, plan_catch
from catchbot.plots import plot_catch
from catchbot.prediction import PredictedCatch
from catchbot.scenario import load_scenario

scenario = load_scenario()  # the "Defaults" scenario: the physical catch
print(
    f"contact {scenario.contact.model}, IK {scenario.ik.method}, "
    f"{scenario.integration_label()}, control period {scenario.control_period_s} s"
)

# %% [markdown]
# ## 1. The throw

# %%
throw = Throw.at_target(0.2, 0.14)
throw.validate(scenario)
print("initial position p_WBall (m):  ", np.array(throw.p_WBall))
print(
    "initial velocity v_WBall (m/s):",
    np.array(throw.v_WBall),
    f"(speed {np.linalg.norm(throw.v_WBall):.2f} m/s)",
)

# %% [markdown]
# ## 2. The predicted catch
#
# The ball is measured once, at the start (as in the thesis), and its ballistic path
# (g = 9.81 m/s^2, no drag) is intersected with the catch plane y_W = 0.35 m. The catch
# pose puts the palm there, its normal against the ball's velocity.

# %%
crossing = plane_crossing(throw.p_WBall, throw.v_WBall, floor_z=scenario.floor_z)
print(f"t_catch = {crossing.time:.4f} s")
print("catch point p_W (m):        ", crossing.p_WBall)
print("ball velocity there (m/s):  ", crossing.v_WBall)
X_TP_catch = catch_pose(crossing.p_WBall, crossing.v_WBall, scenario.plan.side_T)
print("palm normal at the catch, W:", R_W_T @ X_TP_catch[:3, 2])

# %% [markdown]
# ## 3. The plan
#
# The same call the diagram's trajectory source makes when the catch arrives (at t = 0,
# from the home pose). The planner tries the palm's rolls about its normal (the rule's
# side vector turned by 0, 30, ... deg), solves the IK of each catch pose within the
# human arm's joint ranges, and measures how near the ball's path comes to the arm's links
# (`ArmClearance`, Drake's signed distances); it takes the roll whose palm faces the ball
# best and is clear of the arm, the least joint travel breaking ties. The arm then follows
# cubics in the joint angles: to the catch pose at t_catch, a hold of 0.2 s, and to the
# drop pose above the bin.

# %%
plan = plan_catch(
    Q_HOME,
    0.0,
    PredictedCatch.from_crossing(crossing),
    scenario.plan,
    scenario.ik,
    dt=scenario.control_period_s,
    limits=scenario.arm_joint_limits(),
    clearance=ArmClearance().path_clearance,
)
task = plan.task
phases = scenario.phases(task.t_catch)  # the catch's phases: their one owner
print(
    f"plan success {plan.success}; catch {task.t_catch:.3f} s, hold until "
    f"{phases.hold_end:.3f} s, at the drop pose "
    f"{task.t_drop:.3f} s; palm roll {plan.roll_deg:.0f} deg; orientation "
    f"shortfall {math.degrees(plan.orientation_shortfall):.2f} deg; the ball's path "
    f"{1e3 * plan.clearance_m:.0f} mm from the arm's links"
)
q_catch = plan.trajectory().value(task.t_catch).ravel()
angles = anatomical_angles(q_catch)
print("at the catch (deg):", {k: round(v, 1) for k, v in angles.items()})

t = np.linspace(0.0, task.t_drop, 500)
x = np.array([pose_to_task(plan.X_TP(ti)) for ti in t])
x[:, :3] = np.unwrap(x[:, :3], axis=0)
labels = ["theta (deg)", "phi (deg)", "gamma (deg)", "p_x in T (m)", "p_y in T (m)", "p_z in T (m)"]
marks = [(phases.catch, "--"), (phases.hold_end, ":"), (phases.at_drop, "-.")]
fig, axes = plt.subplots(2, 3, figsize=(11, 5), sharex=True)
for k, ax in enumerate(axes.ravel()):
    ax.plot(t, np.degrees(x[:, k]) if k < 3 else x[:, k], lw=1.5)
    for tk, style in marks:
        ax.axvline(tk, color="k", ls=style, lw=0.7)
    ax.set_title(labels[k], fontsize=10)
    ax.grid(alpha=0.3)
for ax in axes[1]:
    ax.set_xlabel("time (s)")
fig.suptitle("The palm's path: catch (--), end of the hold (:), at the drop pose (-.)")
show(fig)

joints = plan.joints
fig, ax = plt.subplots(figsize=(9, 3.5))
for k, name in enumerate(JOINT_NAMES):
    ax.plot(joints.times, joints.q[:, k], lw=1.2, label=name)
ax.axvline(task.t_catch, color="k", ls="--", lw=0.7)
ax.set(xlabel="time (s)", ylabel="q (rad)", title="Joint path (cubics, 1 ms samples)")
ax.legend(fontsize=8, ncol=3)
ax.grid(alpha=0.3)
show(fig)

# %% [markdown]
# ## 4. The diagram
#
# `build_catch_diagram` wires the plant (arm with its PD actuators, ball, bin, room) and
# scene graph to the ball sensor and predictor, the trajectory source, the grasp
# sequencer, a contact monitor and loggers. Below: its systems with their ports, the
# connections, and the start of its Graphviz description (not rendered here).

# %%
built = build_catch_diagram(scenario)
diagram = built.diagram
rows = []
for system in diagram.GetSystems():
    inputs = [system.get_input_port(i).get_name() for i in range(system.num_input_ports())]
    outputs = [system.get_output_port(i).get_name() for i in range(system.num_output_ports())]
    if len(inputs) + len(outputs) > 8:  # the plant: too many to list
        inputs = inputs[:3] + [f"... ({len(inputs)} in all)"]
        outputs = outputs[:3] + [f"... ({len(outputs)} in all)"]
    name, kind = system.get_name(), type(system).__name__
    rows.append([name, kind, ", ".join(inputs) or "-", ", ".join(outputs) or "-"])
show_table(["system", "type", "inputs", "outputs"], rows)

connections = sorted(
    f"{src.get_name()}.{src.get_output_port(int(o)).get_name()} -> "
    f"{dst.get_name()}.{dst.get_input_port(int(i)).get_name()}"
    for (dst, i), (src, o) in diagram.connection_map().items()
)
print(f"{len(connections)} connections:")
print("\n".join("  " + c for c in connections))

dot = diagram.GetGraphvizString(max_depth=1)
print(f"\nGraphviz ({len(dot)} characters), the start of it:\n{dot[:1200]}\n...")

# %% [markdown]
# ## 5. The simulation
#
# By hand first: a `Simulator` on the built diagram, the arm at home with the hand open,
# the ball at its initial state; advance for the thesis's 2.2 s or until the ball has
# settled in the bin; then `measure` turns the logs into a result. The diagram's
# trajectory source made the same plan as above.

# %%
from catchbot.experiment import new_simulator

simulator = new_simulator(diagram, scenario)  # CENIC for the default continuous plant
context = simulator.get_mutable_context()
built.set_initial_state(context, throw.p_WBall, throw.v_WBall)
duration = duration_for(scenario, crossing.time)
start = time.perf_counter()
simulator.Initialize()
built.advance_to(simulator, duration)  # AdvanceTo, and the drag's damping in air
wall = time.perf_counter() - start
print(f"simulated {duration:.2f} s in {wall:.2f} s of wall time")

by_hand = measure(built, context, scenario, throw, duration, wall)
record = built.trajectory_source.record(built.trajectory_source.GetMyContextFromRoot(context))
print(
    f"the diagram planned at t = {record.planned_at:.3f} s for t_catch = "
    f"{record.plan.task.t_catch:.4f} s; same joint path as above: "
    f"{np.allclose(record.plan.joints.q, plan.joints.q)}"
)
print("verdict by hand:", by_hand.result.verdict)

# %% [markdown]
# `run_catch` does all of this in one call:

# %%
run = run_catch(scenario, throw)
result = run.result
print(format_result(result))
assert result.verdict == by_hand.result.verdict
assert math.isclose(
    result.max_position_error_mm, by_hand.result.max_position_error_mm, rel_tol=1e-6
)

# %% [markdown]
# ## 6. Figures
#
# Palm position and orientation errors (actual - desired) and the actuator torques, over
# the whole run and around the impact (cf. the thesis's Figs. 6.15-6.20).

# %%
for png in plot_catch(run, OUT / "plots"):
    display(Image(filename=str(png)))

# %% [markdown]
# The ball's path against the palm's (the palm frame's origin, from the logged joint
# positions): the palm moves up to the catch point on the plane y_W = 0.35 m, meets the
# ball there, and carries it to the bin.

# %%
arm_log = built.loggers["arm_state"].FindLog(context)
t_log = arm_log.sample_times()
q_log = arm_log.data()[built.arm_q_index].T
p_palm = palm_poses(q_log)[:, :3, 3] @ R_W_T.T  # T -> W (same origin)
p_ball = by_hand.p_WBall
p_desired = np.array([plan.X_TP(ti)[:3, 3] for ti in t_log]) @ R_W_T.T
i_catch = int(np.searchsorted(t_log, crossing.time))
i_release = int(np.searchsorted(t_log, result.release_time_s or t_log[-1]))
near = p_ball[:, 1] < 0.8  # the ball's last part of the flight, near the arm

fig = plt.figure(figsize=(12, 9))
ax = fig.add_subplot(2, 2, 1, projection="3d")
ax.plot(*p_ball[near].T, color="tab:orange", lw=1.5, label="ball (y_W < 0.8 m)")
ax.plot(*p_palm.T, color="tab:blue", lw=2, label="palm (actual)")
ax.plot(*p_desired.T, color="k", ls=":", lw=1, label="palm (planned)")
ax.scatter(*crossing.p_WBall, color="tab:red", s=40, label="predicted catch")
ax.scatter(*p_palm[i_release], color="tab:purple", s=40, label="release")
ax.set(xlabel="x_W (m)", ylabel="y_W (m)", zlabel="z_W (m)", title="Near the arm, in W")
ax.set(xlim=(-0.1, 0.5), ylim=(0.0, 0.8), zlim=(-0.85, 0.6))
ax.set_box_aspect((0.6, 0.8, 1.45))
ax.legend(fontsize=7, loc="upper left")

ax = fig.add_subplot(2, 2, 2)
ax.plot(p_ball[:, 1], p_ball[:, 2], color="tab:orange", lw=1.5, label="ball")
ax.plot(p_palm[:, 1], p_palm[:, 2], color="tab:blue", lw=2, label="palm (actual)")
ax.axvline(0.35, color="grey", ls="--", lw=0.8, label="catch plane")
ax.scatter(crossing.p_WBall[1], crossing.p_WBall[2], color="tab:red", s=40, zorder=3)
ax.set(xlabel="y_W (m)", ylabel="z_W (m)", title="The whole flight, side view")
ax.set_aspect("equal")
ax.invert_xaxis()  # the ball flies to -y: left to right
ax.legend(fontsize=8)
ax.grid(alpha=0.3)

ax = fig.add_subplot(2, 2, 3)
ax.plot(p_ball[near, 0], p_ball[near, 2], color="tab:orange", lw=1.5, label="ball")
ax.plot(p_palm[:, 0], p_palm[:, 2], color="tab:blue", lw=2, label="palm (actual)")
ax.plot(p_desired[:, 0], p_desired[:, 2], color="k", ls=":", lw=1, label="palm (planned)")
caught_at, released_at = crossing.p_WBall, p_palm[i_release]
ax.scatter(caught_at[0], caught_at[2], color="tab:red", s=40, zorder=3, label="predicted catch")
ax.scatter(released_at[0], released_at[2], color="tab:purple", s=40, zorder=3, label="release")
ax.set(xlabel="x_W (m)", ylabel="z_W (m)", xlim=(-0.05, 0.45))
ax.set_title("Front view (the thrower's): home -> catch -> bin")
ax.legend(fontsize=8)
ax.grid(alpha=0.3)

ax = fig.add_subplot(2, 2, 4)
ax.plot(t_log, 1e3 * np.linalg.norm(p_ball - p_palm, axis=1), color="tab:blue")
ax.axvline(crossing.time, color="k", ls="--", lw=0.8, label="catch")
ax.axvline(t_log[i_release], color="k", ls=":", lw=0.8, label="release")
ax.set(xlabel="time (s)", ylabel="mm", yscale="log")
ax.set_title("Distance from the palm frame's origin to the ball's centre")
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
fig.tight_layout()
show(fig)

print(
    f"at t_catch: ball {p_ball[i_catch]}, palm {p_palm[i_catch]}, "
    f"{1e3 * np.linalg.norm(p_ball[i_catch] - p_palm[i_catch]):.1f} mm apart"
)
