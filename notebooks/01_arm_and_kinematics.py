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
# # 01 The arm and its kinematics
#
# The thesis's six-DOF arm (section 5.1, Table 5.1) as catchbot models it:
#
# 1. the Denavit-Hartenberg table and the joint limits;
# 2. forward kinematics at the home pose (upper arm vertical, forearm horizontal, palm up:
#    the palm at W (0.1674, 0.3535, -0.333) m, its normal along +z_W);
# 3. a picture of the arm (Drake's VTK renderer) and a sketch of the DH chain;
# 4. Drake's `palm_frame` of `sdf/catchbot_arm.sdf` against the DH forward kinematics at
#    random joint positions: the model and the table are the same arm;
# 5. inverse kinematics round trips with both methods, `"robust"` (damped least squares on
#    the exact Jacobian) and `"thesis"` (Newton-Raphson with a forward-difference
#    Jacobian, as in Appendix A);
# 6. IK iterations per control step along one thesis catch path (target (0.2, 0.14) m);
# 7. the corner throw (0.4, 0.35) m, whose exact catch pose is out of the arm's reach.
#
# Frames: the thesis works in T (y up, origin at the shoulder, Drake's frame `arm_base`);
# the world W is z up with the same origin, x_W = x_T, y_W = -z_T, z_W = y_T. The ball
# flies towards -y_W and is caught on the plane y_W = 0.35 m.

# %%

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Image, display

from catchbot.notebook import setup, show, show_table

QUICK, OUT, REPO = setup("01_arm_and_kinematics")

# %%
import math

from catchbot.ballistics import plane_crossing, thesis_throw
from catchbot.kinematics import (
    DH_TABLE,
    HUMAN_JOINT_LIMITS,
    JOINT_NAMES,
    Q_HOME,
    R_W_T,
    WIDE_JOINT_LIMITS,
    IkConfig,
    forward_kinematics,
    pose_error,
    pose_to_task,
    solve_ik,
    to_world,
)
from catchbot.planning import catch_pose, plan_catch, thesis_plan
from catchbot.prediction import PredictedCatch

# This notebook follows the thesis's method: its catch rule, its task-space cubics and
# the wide joint ranges its catch poses need (the defaults keep the human arm's ranges:
# notebook 02).
ARM_JOINT_LIMITS = WIDE_JOINT_LIMITS

# %% [markdown]
# ## The DH table
#
# Standard DH, one row T = Rz(theta) Tz(d) Tx(a) Rx(alpha) (eq. 5.1). Rows whose theta is a
# joint variable are the six joints; the others are fixed offsets of the chain. The last
# frame is the palm frame P: z_P is the palm normal, y_P the side of the palm.

# %%
rows = []
for k, row in enumerate(DH_TABLE, start=1):
    if row.joint is None:
        theta, joint = f"{math.degrees(row.theta):g} (fixed)", ""
    else:
        theta = f"q{row.joint + 1}" + (f" + {math.degrees(row.theta):g}" if row.theta else "")
        joint = JOINT_NAMES[row.joint]
    rows.append([k, f"{row.a:.8g}", f"{math.degrees(row.alpha):g}", f"{row.d:g}", theta, joint])
show_table(["row", "a (m)", "alpha (deg)", "d (m)", "theta (deg)", "joint"], rows)

wide, human = WIDE_JOINT_LIMITS, HUMAN_JOINT_LIMITS
degrees = np.degrees([wide.lower, wide.upper, human.lower, human.upper, Q_HOME]).T
limits = [
    [k + 1, name, *(f"{d:.1f}" for d in row)]
    for k, (name, row) in enumerate(zip(JOINT_NAMES, degrees))
]
show_table(
    [
        "joint",
        "name",
        "wide lower (deg)",
        "wide upper (deg)",
        "human lower (deg)",
        "human upper (deg)",
        "home (deg)",
    ],
    limits,
)

# %% [markdown]
# ## Forward kinematics at the home pose
#
# `forward_kinematics(q)` is X_TP, the palm frame in T; `to_world` turns it into X_WP.

# %%
X_TP_home = forward_kinematics(Q_HOME)
X_WP_home = to_world(X_TP_home)
print("X_WP at home:")
print(X_WP_home)
print("palm position in W (m): ", X_WP_home[:3, 3])
print("palm normal z_P in W:   ", X_WP_home[:3, 2])
print("palm side y_P in W:     ", X_WP_home[:3, 1])
print("task components (theta, phi, gamma rad; px, py, pz m in T):", pose_to_task(X_TP_home))

assert np.allclose(X_WP_home[:3, 3], [0.1674, 0.3535, -0.333], atol=5e-4)
assert np.allclose(X_WP_home[:3, 2], [0.0, 0.0, 1.0], atol=1e-9)  # palm up

# %% [markdown]
# ## The arm, drawn
#
# `catchbot.render.draw_arm` renders the scene (arm, bin, room) with Drake's VTK renderer,
# headless; the matplotlib renderer sketches the DH chain with the palm frame.

# %%
from catchbot.render import draw_arm

try:
    png = draw_arm(OUT / "arm_home_vtk.png", renderer="vtk")
    display(Image(filename=str(png)))
except Exception as e:  # no OpenGL on this machine: the sketch below still works
    print(f"the VTK renderer failed here ({type(e).__name__}: {e})")
display(Image(filename=str(draw_arm(OUT / "arm_home_sketch.png", renderer="matplotlib"))))

# %% [markdown]
# ## Drake's model against the DH table
#
# A `MultibodyPlant` with `sdf/catchbot_arm.sdf`, its `arm_base` frame welded to the world
# by R_W_T. At random joint positions within the limits, the pose of Drake's `palm_frame`
# in `arm_base` is compared with the DH forward kinematics.

# %%
from importlib.resources import files

from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

arm_sdf = files("catchbot.models") / "catchbot_arm.sdf"  # sdf/, installed as catchbot.models
plant = MultibodyPlant(time_step=1e-3)
(arm,) = Parser(plant).AddModels(str(arm_sdf))
plant.WeldFrames(
    plant.world_frame(),
    plant.GetFrameByName("arm_base", arm),
    RigidTransform(RotationMatrix(R_W_T), np.zeros(3)),
)
plant.Finalize()
plant_context = plant.CreateDefaultContext()
base = plant.GetFrameByName("arm_base", arm)
palm = plant.GetFrameByName("palm_frame", arm)
joints = [plant.GetJointByName(name, arm) for name in JOINT_NAMES]

rng = np.random.default_rng(0)
rows = []
for k in range(6):
    q = Q_HOME if k == 0 else rng.uniform(ARM_JOINT_LIMITS.lower, ARM_JOINT_LIMITS.upper)
    for joint, qi in zip(joints, q):
        joint.set_angle(plant_context, float(qi))
    X_drake = plant.CalcRelativeTransform(plant_context, base, palm).GetAsMatrix4()
    X_W_drake = palm.CalcPoseInWorld(plant_context).GetAsMatrix4()
    dp, dr = pose_error(X_drake, forward_kinematics(q))
    dp_W = np.linalg.norm(X_W_drake[:3, 3] - to_world(forward_kinematics(q))[:3, 3])
    rows.append(
        [
            "home" if k == 0 else k,
            np.array2string(np.asarray(q), precision=2),
            f"{dp:.1e}",
            f"{dr:.1e}",
            f"{dp_W:.1e}",
        ]
    )
    assert dp < 1e-9 and dr < 1e-6 and dp_W < 1e-9
show_table(
    [
        "q",
        "joint positions (rad)",
        "position diff in T (m)",
        "rotation diff (rad)",
        "position diff in W (m)",
    ],
    rows,
)

# %% [markdown]
# ## Inverse kinematics round trips
#
# For random joint positions q: the target is X = FK(q), the seed q perturbed by about
# 0.3 rad per joint, and `solve_ik` must bring the palm back to X (to 0.25 mm / 0.25 mrad,
# the thesis's tolerance). The joints it finds need not be q (an arm has several
# solutions for one pose); the pose is what counts.

# %%
rng = np.random.default_rng(1)
rows = []
for k in range(5):
    q_true = rng.uniform(ARM_JOINT_LIMITS.lower, ARM_JOINT_LIMITS.upper)
    X = forward_kinematics(q_true)
    seed = ARM_JOINT_LIMITS.clip(q_true + rng.normal(0.0, 0.3, 6))
    for method in ("robust", "thesis"):
        r = solve_ik(X, seed, IkConfig(method=method), ARM_JOINT_LIMITS)
        rows.append(
            [
                k + 1,
                method,
                r.status.value,
                r.iterations,
                f"{1e3 * r.position_error:.3g}",
                f"{math.degrees(r.rotation_error):.3g}",
                f"{np.max(np.abs(r.q - q_true)):.3g}",
            ]
        )
show_table(
    [
        "target",
        "method",
        "status",
        "iterations",
        "position error (mm)",
        "rotation error (deg)",
        "max abs(q - q_true) (rad)",
    ],
    rows,
)

# %% [markdown]
# ## Iterations per control step along a catch path
#
# The thesis solves the IK at every control step, each from the previous solution, and
# reports about 4 Newton-Raphson iterations per step (section 5.1.2). Here:
# `plan_catch` for the throw to (0.2, 0.14) m, at the 1 ms control step of the
# simulation and at a coarser 10 ms, with both methods. Steps where the target does not
# move (the hold at the catch pose, after the drop) are not solved again and count 0.

# %%
crossing = plane_crossing(*thesis_throw(0.2, 0.14))
print(f"catch at t = {crossing.time:.3f} s, p_W = {crossing.p_WBall}, v_W = {crossing.v_WBall}")

paths, rows = {}, []
for method in ("robust", "thesis"):
    for dt in (1e-3, 1e-2):
        plan = plan_catch(
            Q_HOME,
            0.0,
            PredictedCatch.from_crossing(crossing),
            thesis_plan(),
            IkConfig(method=method),
            dt=dt,
            limits=ARM_JOINT_LIMITS,
        )
        paths[method, dt] = plan.joints
        it = plan.joints.iterations
        solved = it[it > 0]
        rows.append(
            [
                method,
                f"{1e3 * dt:g} ms",
                plan.joints.status.value,
                len(it),
                len(solved),
                f"{solved.mean():.2f}",
                int(solved.max()),
                " ".join(f"{n}:{c}" for n, c in zip(*np.unique(solved, return_counts=True))),
            ]
        )
show_table(
    [
        "method",
        "step",
        "status",
        "steps",
        "solved",
        "mean iterations",
        "max",
        "histogram (iterations:steps)",
    ],
    rows,
)

fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
for ax, dt in zip(axes, (1e-3, 1e-2)):
    for method, marker in (("robust", "o"), ("thesis", "x")):
        path = paths[method, dt]
        solved = path.iterations > 0
        ax.plot(path.times[solved], path.iterations[solved], marker, ms=3, ls="none", label=method)
    ax.axvline(crossing.time, color="k", ls="--", lw=0.8, label="catch")
    ax.set(ylabel="iterations", title=f"IK iterations per step, {1e3 * dt:g} ms step")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
axes[-1].set_xlabel("time (s)")
show(fig)

# %% [markdown]
# At 1 ms the target moves so little between steps that one iteration from the previous
# solution is enough for either method; the thesis's "about 4" belongs to larger steps
# or a looser start.
#
# ## The corner throw (0.4, 0.35) m: a catch pose out of reach
#
# The thesis's rule turns the palm normal against the ball's velocity at the catch. For
# the top outer corner of the grid no joint positions give that orientation at that point.
# `plan_catch` then keeps the palm at the catch point and turns it as near to the rule's
# orientation as the arm allows, and reports the difference as `orientation_shortfall`
# (about 15 deg here). With the `"thesis"` method the same path may still stop at a joint
# limit (its Newton steps know nothing of the limits): the printout says where.

# %%
corner = plane_crossing(*thesis_throw(0.4, 0.35))
X_exact = catch_pose(corner.p_WBall, corner.v_WBall)
exact = solve_ik(X_exact, Q_HOME, IkConfig(method="robust"), ARM_JOINT_LIMITS)
print(
    f"the exact catch pose from home, robust IK: {exact.status.value}, "
    f"{1e3 * exact.position_error:.1f} mm / "
    f"{math.degrees(exact.rotation_error):.1f} deg away"
)

corner_plans = {}
for method in ("robust", "thesis"):
    plan = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(corner),
        thesis_plan(),
        IkConfig(method=method),
        limits=ARM_JOINT_LIMITS,
    )
    corner_plans[method] = plan
    failed = (
        f", failed at t = {plan.joints.failed_at:.3f} s"
        if plan.joints.failed_at is not None
        else ""
    )
    print(
        f"{method}: plan success {plan.success}, joint path "
        f"{plan.joints.status.value}{failed}, orientation shortfall "
        f"{math.degrees(plan.orientation_shortfall):.2f} deg"
    )

plan = corner_plans["robust"]
X_reached = plan.task.X_TP_catch
dp, dr = pose_error(X_reached, X_exact)
n_exact, n_reached = R_W_T @ X_exact[:3, 2], R_W_T @ X_reached[:3, 2]
print(
    f"planned catch pose vs the rule's: position {1e3 * dp:.3f} mm, rotation "
    f"{math.degrees(dr):.2f} deg"
)
print("palm normal in W, the rule's:   ", n_exact)
print("palm normal in W, planned:      ", n_reached)
print(
    f"angle between the normals: "
    f"{math.degrees(math.acos(np.clip(n_exact @ n_reached, -1, 1))):.2f} deg"
)
assert 10.0 < math.degrees(plan.orientation_shortfall) < 20.0

i_catch = int(np.searchsorted(plan.joints.times, corner.time))
q_catch = plan.joints.q[i_catch]
margin = np.minimum(q_catch - ARM_JOINT_LIMITS.lower, ARM_JOINT_LIMITS.upper - q_catch)
print("joints at the catch (rad):", q_catch)
print("distance to the nearest limit (deg):", np.degrees(margin))

# %% [markdown]
# The arm at home and at the planned corner catch (a sketch of the DH chain in W), with the
# palm normal the rule asks for (against the ball) and the one the arm gives.

# %%
from catchbot.kinematics import dh_frames


def chain_in_world(q):
    return np.array([to_world(F)[:3, 3] for F in dh_frames(q)])


fig = plt.figure(figsize=(12, 5.5))
ax3 = fig.add_subplot(1, 2, 1, projection="3d")
ax2 = fig.add_subplot(1, 2, 2)
tip = corner.p_WBall
v = corner.v_WBall / np.linalg.norm(corner.v_WBall)
arm_style = dict(marker="o", lw=3, ms=4)
lines = [
    (chain_in_world(Q_HOME), dict(arm_style, color="tab:grey", label="arm at home")),
    (chain_in_world(q_catch), dict(arm_style, color="tab:blue", label="arm at the corner catch")),
    ([tip, tip + 0.15 * n_exact], dict(color="tab:red", lw=2, label="palm normal, rule")),
    ([tip, tip + 0.15 * n_reached], dict(color="tab:green", lw=2, label="palm normal, planned")),
    ([tip - 0.3 * v, tip], dict(color="tab:orange", ls="--", label="ball, its last 0.3 m")),
]
for points, style in lines:
    p = np.asarray(points)
    ax3.plot(*p.T, **style)
    ax2.plot(p[:, 0], p[:, 2], **style)
ax3.set(
    xlabel="x_W (m)",
    ylabel="y_W (m)",
    zlabel="z_W (m)",
    xlim=(-0.2, 0.5),
    ylim=(-0.1, 0.6),
    zlim=(-0.4, 0.6),
    title="From the front right",
)
ax3.set_box_aspect((0.7, 0.7, 1.0))
ax3.view_init(elev=20, azim=-60)
ax3.legend(fontsize=8, loc="upper left")
ax2.set(xlabel="x_W (m)", ylabel="z_W (m)", title="From the front (the thrower's view)")
ax2.set_aspect("equal")
ax2.grid(alpha=0.3)
show(fig)
