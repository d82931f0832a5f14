"""Writes the notebooks in notebooks/ from the cells below, without outputs.

    python tools/make_notebooks.py            # (re)write notebooks/*.ipynb
    python tools/make_notebooks.py --check    # exit 1 if notebooks/ is not what this writes
    python tools/make_notebooks.py --out DIR  # write them somewhere else

The notebooks are committed as this script writes them: no outputs, no execution counts,
stable cell ids, so that a diff of a notebook is a diff of its code. Edit the cells here and
re-run the script; tests/test_notebooks.py checks that the two agree and that every notebook
runs top to bottom (quick mode: CATCHBOT_NOTEBOOK_QUICK=1).
"""

import argparse
import sys
import textwrap
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

REPO = Path(__file__).resolve().parents[1]
NOTEBOOKS_DIR = REPO / "notebooks"

KERNELSPEC = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}


def _md(text: str):
    return new_markdown_cell(textwrap.dedent(text).strip("\n"))


def _code(text: str):
    return new_code_cell(textwrap.dedent(text).strip("\n"))


# Shared by every notebook: headless matplotlib, the repository root, output folder, `show`.
SETUP = '''
import io
import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless; figures are shown as PNG images by show() below
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Image, Markdown, display


def find_repo_root(start=None) -> Path:
    """The catchbot repository: the first folder at or above `start` (the working directory)
    with pyproject.toml and catchbot/, else the folder the installed package lives in."""
    here = Path(start or Path.cwd()).resolve()
    for folder in (here, *here.parents):
        if (folder / "pyproject.toml").is_file() and (folder / "catchbot").is_dir():
            return folder
    import catchbot

    return Path(catchbot.__file__).resolve().parents[1]


REPO = find_repo_root()
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))
# Quick mode (set by tests/test_notebooks.py): the same steps on less work.
QUICK = os.environ.get("CATCHBOT_NOTEBOOK_QUICK", "") not in ("", "0")
# Files the notebook writes (images, results): catchbot_out/notebooks/<notebook>/ by default.
OUT = Path(os.environ.get("CATCHBOT_NOTEBOOK_OUT") or REPO / "catchbot_out" / "notebooks")
OUT = OUT / "{name}"
OUT.mkdir(parents=True, exist_ok=True)
np.set_printoptions(precision=4, suppress=True)


def show(fig, dpi=90):
    """Display a matplotlib figure as a PNG (whatever the backend) and close it."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    display(Image(data=buffer.getvalue()))


def markdown_table(header, rows) -> str:
    """A markdown table from a header and rows of cells (already formatted)."""
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]
    return "\\n".join(lines)


print(f"repository {REPO}\\nquick mode {QUICK}\\noutputs in {OUT}")
'''


def _setup(name: str):
    return _code(SETUP.replace("{name}", name))


# ---------------------------------------------------------------------------------------------
# 01: the arm and its kinematics.


def arm_and_kinematics() -> list:
    return [
        _md("""
        # 01 The arm and its kinematics

        The thesis's six-DOF arm (section 5.1, Table 5.1) as catchbot models it:

        1. the Denavit-Hartenberg table and the joint limits;
        2. forward kinematics at the home pose (upper arm vertical, forearm horizontal, palm up:
           the palm at W (0.1674, 0.3535, -0.333) m, its normal along +z_W);
        3. a picture of the arm (Drake's VTK renderer) and a sketch of the DH chain;
        4. Drake's `palm_frame` of `sdf/catchbot_arm.sdf` against the DH forward kinematics at
           random joint positions: the model and the table are the same arm;
        5. inverse kinematics round trips with both methods, `"robust"` (damped least squares on
           the exact Jacobian) and `"thesis"` (Newton-Raphson with a forward-difference
           Jacobian, as in Appendix A);
        6. IK iterations per control step along one thesis catch path (target (0.2, 0.14) m);
        7. the corner throw (0.4, 0.35) m, whose exact catch pose is out of the arm's reach.

        Frames: the thesis works in T (y up, origin at the shoulder, Drake's frame `arm_base`);
        the world W is z up with the same origin, x_W = x_T, y_W = -z_T, z_W = y_T. The ball
        flies towards -y_W and is caught on the plane y_W = 0.35 m.
        """),
        _setup("01_arm_and_kinematics"),
        _code("""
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

        # This notebook follows the thesis's method: its catch rule, its task-space cubics and
        # the wide joint ranges its catch poses need (the defaults keep the human arm's ranges:
        # notebook 02).
        ARM_JOINT_LIMITS = WIDE_JOINT_LIMITS
        """),
        _md("""
        ## The DH table

        Standard DH, one row T = Rz(theta) Tz(d) Tx(a) Rx(alpha) (eq. 5.1). Rows whose theta is a
        joint variable are the six joints; the others are fixed offsets of the chain. The last
        frame is the palm frame P: z_P is the palm normal, y_P the side of the palm.
        """),
        _code("""
        rows = []
        for k, row in enumerate(DH_TABLE, start=1):
            if row.joint is None:
                theta, joint = f"{math.degrees(row.theta):g} (fixed)", ""
            else:
                theta = f"q{row.joint + 1}" + (f" + {math.degrees(row.theta):g}" if row.theta
                                               else "")
                joint = JOINT_NAMES[row.joint]
            rows.append([k, f"{row.a:.8g}", f"{math.degrees(row.alpha):g}", f"{row.d:g}",
                         theta, joint])
        display(Markdown(markdown_table(
            ["row", "a (m)", "alpha (deg)", "d (m)", "theta (deg)", "joint"], rows)))

        limits = [[k + 1, name, f"{math.degrees(lo):.1f}", f"{math.degrees(hi):.1f}",
                   f"{math.degrees(h_lo):.1f}", f"{math.degrees(h_hi):.1f}",
                   f"{math.degrees(q):.1f}"]
                  for k, (name, lo, hi, h_lo, h_hi, q) in enumerate(zip(
                      JOINT_NAMES, WIDE_JOINT_LIMITS.lower, WIDE_JOINT_LIMITS.upper,
                      HUMAN_JOINT_LIMITS.lower, HUMAN_JOINT_LIMITS.upper, Q_HOME))]
        display(Markdown(markdown_table(
            ["joint", "name", "wide lower (deg)", "wide upper (deg)", "human lower (deg)",
             "human upper (deg)", "home (deg)"], limits)))
        """),
        _md("""
        ## Forward kinematics at the home pose

        `forward_kinematics(q)` is X_TP, the palm frame in T; `to_world` turns it into X_WP.
        """),
        _code("""
        X_TP_home = forward_kinematics(Q_HOME)
        X_WP_home = to_world(X_TP_home)
        print("X_WP at home:")
        print(X_WP_home)
        print("palm position in W (m): ", X_WP_home[:3, 3])
        print("palm normal z_P in W:   ", X_WP_home[:3, 2])
        print("palm side y_P in W:     ", X_WP_home[:3, 1])
        print("task components (theta, phi, gamma rad; px, py, pz m in T):",
              pose_to_task(X_TP_home))

        assert np.allclose(X_WP_home[:3, 3], [0.1674, 0.3535, -0.333], atol=5e-4)
        assert np.allclose(X_WP_home[:3, 2], [0.0, 0.0, 1.0], atol=1e-9)  # palm up
        """),
        _md("""
        ## The arm, drawn

        `catchbot.render.draw_arm` renders the scene (arm, bin, room) with Drake's VTK renderer,
        headless; the matplotlib renderer sketches the DH chain with the palm frame.
        """),
        _code("""
        from catchbot.render import draw_arm

        try:
            png = draw_arm(OUT / "arm_home_vtk.png", renderer="vtk")
            display(Image(filename=str(png)))
        except Exception as e:  # no OpenGL on this machine: the sketch below still works
            print(f"the VTK renderer failed here ({type(e).__name__}: {e})")
        display(Image(filename=str(draw_arm(OUT / "arm_home_sketch.png",
                                            renderer="matplotlib"))))
        """),
        _md("""
        ## Drake's model against the DH table

        A `MultibodyPlant` with `sdf/catchbot_arm.sdf`, its `arm_base` frame welded to the world
        by R_W_T. At random joint positions within the limits, the pose of Drake's `palm_frame`
        in `arm_base` is compared with the DH forward kinematics.
        """),
        _code("""
        from pydrake.math import RigidTransform, RotationMatrix
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import MultibodyPlant

        from catchbot.arm_model import model_path

        plant = MultibodyPlant(time_step=1e-3)
        (arm,) = Parser(plant).AddModels(model_path("catchbot_arm.sdf"))
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("arm_base", arm),
                         RigidTransform(RotationMatrix(R_W_T), np.zeros(3)))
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
            rows.append(["home" if k == 0 else k, np.array2string(np.asarray(q), precision=2),
                         f"{dp:.1e}", f"{dr:.1e}", f"{dp_W:.1e}"])
            assert dp < 1e-9 and dr < 1e-6 and dp_W < 1e-9
        display(Markdown(markdown_table(
            ["q", "joint positions (rad)", "position diff in T (m)", "rotation diff (rad)",
             "position diff in W (m)"], rows)))
        """),
        _md("""
        ## Inverse kinematics round trips

        For random joint positions q: the target is X = FK(q), the seed q perturbed by about
        0.3 rad per joint, and `solve_ik` must bring the palm back to X (to 0.25 mm / 0.25 mrad,
        the thesis's tolerance). The joints it finds need not be q (an arm has several
        solutions for one pose); the pose is what counts.
        """),
        _code("""
        rng = np.random.default_rng(1)
        rows = []
        for k in range(5):
            q_true = rng.uniform(ARM_JOINT_LIMITS.lower, ARM_JOINT_LIMITS.upper)
            X = forward_kinematics(q_true)
            seed = ARM_JOINT_LIMITS.clip(q_true + rng.normal(0.0, 0.3, 6))
            for method in ("robust", "thesis"):
                r = solve_ik(X, seed, IkConfig(method=method), ARM_JOINT_LIMITS)
                rows.append([k + 1, method, r.status.value, r.iterations,
                             f"{1e3 * r.position_error:.3g}",
                             f"{math.degrees(r.rotation_error):.3g}",
                             f"{np.max(np.abs(r.q - q_true)):.3g}"])
        display(Markdown(markdown_table(
            ["target", "method", "status", "iterations", "position error (mm)",
             "rotation error (deg)", "max abs(q - q_true) (rad)"], rows)))
        """),
        _md("""
        ## Iterations per control step along a catch path

        The thesis solves the IK at every control step, each from the previous solution, and
        reports about 4 Newton-Raphson iterations per step (section 5.1.2). Here:
        `plan_catch` for the throw to (0.2, 0.14) m, at the 1 ms control step of the
        simulation and at a coarser 10 ms, with both methods. Steps where the target does not
        move (the hold at the catch pose, after the drop) are not solved again and count 0.
        """),
        _code("""
        crossing = plane_crossing(*thesis_throw(0.2, 0.14))
        print(f"catch at t = {crossing.time:.3f} s, p_W = {crossing.p_WBall}, "
              f"v_W = {crossing.v_WBall}")

        paths, rows = {}, []
        for method in ("robust", "thesis"):
            for dt in (1e-3, 1e-2):
                plan = plan_catch(Q_HOME, 0.0, crossing.time, crossing.p_WBall, crossing.v_WBall,
                                  thesis_plan(), IkConfig(method=method), dt=dt,
                                  limits=ARM_JOINT_LIMITS)
                paths[method, dt] = plan.joints
                it = plan.joints.iterations
                solved = it[it > 0]
                rows.append([method, f"{1e3 * dt:g} ms", plan.joints.status.value, len(it),
                             len(solved), f"{solved.mean():.2f}", int(solved.max()),
                             " ".join(f"{n}:{c}" for n, c in zip(*np.unique(solved,
                                                                           return_counts=True)))])
        display(Markdown(markdown_table(
            ["method", "step", "status", "steps", "solved", "mean iterations", "max",
             "histogram (iterations:steps)"], rows)))

        fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
        for ax, dt in zip(axes, (1e-3, 1e-2)):
            for method, marker in (("robust", "o"), ("thesis", "x")):
                path = paths[method, dt]
                solved = path.iterations > 0
                ax.plot(path.times[solved], path.iterations[solved], marker, ms=3, ls="none",
                        label=method)
            ax.axvline(crossing.time, color="k", ls="--", lw=0.8, label="catch")
            ax.set(ylabel="iterations", title=f"IK iterations per step, {1e3 * dt:g} ms step")
            ax.legend(loc="upper right", fontsize=8)
            ax.grid(alpha=0.3)
        axes[-1].set_xlabel("time (s)")
        show(fig)
        """),
        _md("""
        At 1 ms the target moves so little between steps that one iteration from the previous
        solution is enough for either method; the thesis's "about 4" belongs to larger steps
        or a looser start.

        ## The corner throw (0.4, 0.35) m: a catch pose out of reach

        The thesis's rule turns the palm normal against the ball's velocity at the catch. For
        the top outer corner of the grid no joint positions give that orientation at that point.
        `plan_catch` then keeps the palm at the catch point and turns it as near to the rule's
        orientation as the arm allows, and reports the difference as `orientation_shortfall`
        (about 15 deg here). With the `"thesis"` method the same path may still stop at a joint
        limit (its Newton steps know nothing of the limits): the printout says where.
        """),
        _code("""
        corner = plane_crossing(*thesis_throw(0.4, 0.35))
        X_exact = catch_pose(corner.p_WBall, corner.v_WBall)
        exact = solve_ik(X_exact, Q_HOME, IkConfig(method="robust"), ARM_JOINT_LIMITS)
        print(f"the exact catch pose from home, robust IK: {exact.status.value}, "
              f"{1e3 * exact.position_error:.1f} mm / "
              f"{math.degrees(exact.rotation_error):.1f} deg away")

        corner_plans = {}
        for method in ("robust", "thesis"):
            plan = plan_catch(Q_HOME, 0.0, corner.time, corner.p_WBall, corner.v_WBall,
                              thesis_plan(), IkConfig(method=method), limits=ARM_JOINT_LIMITS)
            corner_plans[method] = plan
            failed = (f", failed at t = {plan.joints.failed_at:.3f} s"
                      if plan.joints.failed_at is not None else "")
            print(f"{method}: plan success {plan.success}, joint path "
                  f"{plan.joints.status.value}{failed}, orientation shortfall "
                  f"{math.degrees(plan.orientation_shortfall):.2f} deg")

        plan = corner_plans["robust"]
        X_reached = plan.task.X_TP_catch
        dp, dr = pose_error(X_reached, X_exact)
        n_exact, n_reached = R_W_T @ X_exact[:3, 2], R_W_T @ X_reached[:3, 2]
        print(f"planned catch pose vs the rule's: position {1e3 * dp:.3f} mm, rotation "
              f"{math.degrees(dr):.2f} deg")
        print("palm normal in W, the rule's:   ", n_exact)
        print("palm normal in W, planned:      ", n_reached)
        print(f"angle between the normals: "
              f"{math.degrees(math.acos(np.clip(n_exact @ n_reached, -1, 1))):.2f} deg")
        assert 10.0 < math.degrees(plan.orientation_shortfall) < 20.0

        i_catch = int(np.searchsorted(plan.joints.times, corner.time))
        q_catch = plan.joints.q[i_catch]
        margin = np.minimum(q_catch - ARM_JOINT_LIMITS.lower, ARM_JOINT_LIMITS.upper - q_catch)
        print("joints at the catch (rad):", q_catch)
        print("distance to the nearest limit (deg):", np.degrees(margin))
        """),
        _md("""
        The arm at home and at the planned corner catch (a sketch of the DH chain in W), with the
        palm normal the rule asks for (against the ball) and the one the arm gives.
        """),
        _code("""
        from catchbot.kinematics import dh_frames


        def chain_in_world(q):
            return np.array([to_world(F)[:3, 3] for F in dh_frames(q)])


        fig = plt.figure(figsize=(12, 5.5))
        ax3 = fig.add_subplot(1, 2, 1, projection="3d")
        ax2 = fig.add_subplot(1, 2, 2)
        tip = corner.p_WBall
        v = corner.v_WBall / np.linalg.norm(corner.v_WBall)
        lines = [(chain_in_world(Q_HOME), dict(color="tab:grey", marker="o", lw=3, ms=4,
                                                label="arm at home")),
                 (chain_in_world(q_catch), dict(color="tab:blue", marker="o", lw=3, ms=4,
                                                 label="arm at the corner catch")),
                 (np.array([tip, tip + 0.15 * n_exact]), dict(color="tab:red", lw=2,
                                                              label="palm normal, rule")),
                 (np.array([tip, tip + 0.15 * n_reached]), dict(color="tab:green", lw=2,
                                                                label="palm normal, planned")),
                 (np.array([tip - 0.3 * v, tip]), dict(color="tab:orange", ls="--",
                                                        label="ball, its last 0.3 m"))]
        for p, style in lines:
            ax3.plot(*p.T, **style)
            ax2.plot(p[:, 0], p[:, 2], **style)
        ax3.set(xlabel="x_W (m)", ylabel="y_W (m)", zlabel="z_W (m)", xlim=(-0.2, 0.5),
                ylim=(-0.1, 0.6), zlim=(-0.4, 0.6), title="From the front right")
        ax3.set_box_aspect((0.7, 0.7, 1.0))
        ax3.view_init(elev=20, azim=-60)
        ax3.legend(fontsize=8, loc="upper left")
        ax2.set(xlabel="x_W (m)", ylabel="z_W (m)", title="From the front (the thrower's view)")
        ax2.set_aspect("equal")
        ax2.grid(alpha=0.3)
        show(fig)
        """),
    ]


# ---------------------------------------------------------------------------------------------
# 02: one catch, step by step.


def one_catch() -> list:
    return [
        _md("""
        # 02 One catch, step by step

        The thesis's throw to the target (0.2, 0.14) m on the catch plane, followed through
        catchbot's pieces:

        1. the throw (`Throw.at_target`: 5.2 m/s at 45 deg, crossing the plane y_W = 0.35 m at
           x = 0.2, z = 0.14 at the height it was thrown from);
        2. the predicted catch (`plane_crossing`: the ballistic path meets the plane);
        3. the plan (`plan_catch`): cubics in the six task components (ZXZ Euler angles and
           palm position, in T) to the catch pose, a hold, the move to the drop pose; and the
           joint path the IK makes of it;
        4. the Drake diagram (`build_catch_diagram`): its systems and how they are connected;
        5. the simulation, first by hand (Simulator on the built diagram), then with
           `run_catch`, which does the same in one call, and the result;
        6. the figures of the run (`plot_catch`, like the thesis's Figs. 6.15-6.20) and the
           ball's path against the palm's.
        """),
        _setup("02_one_catch"),
        _code("""
        import math
        import time

        from catchbot.ballistics import plane_crossing
        from catchbot.clearance import ArmClearance
        from catchbot.cli import format_result
        from catchbot.diagram import build_catch_diagram
        from catchbot.experiment import Throw, duration_for, run_catch
        from catchbot.measurement import measure
        from catchbot.kinematics import JOINT_NAMES, Q_HOME, R_W_T, anatomical_angles, pose_to_task
        from catchbot.metrics import palm_poses
        from catchbot.planning import catch_pose, plan_catch
        from catchbot.plots import plot_catch
        from catchbot.scenario import load_scenario

        scenario = load_scenario()  # the "Defaults" scenario: the physical catch
        print(f"contact {scenario.contact.model}, IK {scenario.ik.method}, "
              f"{scenario.integration_label()}, control period {scenario.control_period_s} s")
        """),
        _md("## 1. The throw"),
        _code("""
        throw = Throw.at_target(0.2, 0.14)
        throw.validate(scenario)
        print("initial position p_WBall (m):  ", np.array(throw.p_WBall))
        print("initial velocity v_WBall (m/s):", np.array(throw.v_WBall),
              f"(speed {np.linalg.norm(throw.v_WBall):.2f} m/s)")
        """),
        _md("""
        ## 2. The predicted catch

        The ball is measured once, at the start (as in the thesis), and its ballistic path
        (g = 9.81 m/s^2, no drag) is intersected with the catch plane y_W = 0.35 m. The catch
        pose puts the palm there, its normal against the ball's velocity.
        """),
        _code("""
        crossing = plane_crossing(throw.p_WBall, throw.v_WBall, floor_z=scenario.floor_z)
        print(f"t_catch = {crossing.time:.4f} s")
        print("catch point p_W (m):        ", crossing.p_WBall)
        print("ball velocity there (m/s):  ", crossing.v_WBall)
        X_TP_catch = catch_pose(crossing.p_WBall, crossing.v_WBall, scenario.plan.side_T)
        print("palm normal at the catch, W:", R_W_T @ X_TP_catch[:3, 2])
        """),
        _md("""
        ## 3. The plan

        The same call the diagram's trajectory source makes when the catch arrives (at t = 0,
        from the home pose). The planner tries the palm's rolls about its normal (the rule's
        side vector turned by 0, 30, ... deg), solves the IK of each catch pose within the
        human arm's joint ranges, and measures how near the ball's path comes to the arm's links
        (`ArmClearance`, Drake's signed distances); it takes the roll whose palm faces the ball
        best and is clear of the arm, the least joint travel breaking ties. The arm then follows
        cubics in the joint angles: to the catch pose at t_catch, a hold of 0.2 s, and to the
        drop pose above the bin.
        """),
        _code("""
        plan = plan_catch(Q_HOME, 0.0, crossing.time, crossing.p_WBall, crossing.v_WBall,
                          scenario.plan, scenario.ik, dt=scenario.control_period_s,
                          limits=scenario.arm_joint_limits(),
                          clearance=ArmClearance().path_clearance)
        task = plan.task
        print(f"plan success {plan.success}; catch {task.t_catch:.3f} s, hold until "
              f"{task.t_catch + scenario.plan.hold_s:.3f} s, at the drop pose "
              f"{task.t_release:.3f} s; palm roll {plan.roll_deg:.0f} deg; orientation "
              f"shortfall {math.degrees(plan.orientation_shortfall):.2f} deg; the ball's path "
              f"{1e3 * plan.clearance_m:.0f} mm from the arm's links")
        q_catch = plan.trajectory().value(task.t_catch).ravel()
        angles = anatomical_angles(q_catch)
        print("at the catch (deg):", {k: round(v, 1) for k, v in angles.items()})

        t = np.linspace(0.0, task.t_release, 500)
        x = np.array([pose_to_task(plan.X_TP(ti)) for ti in t])
        x[:, :3] = np.unwrap(x[:, :3], axis=0)
        labels = ["theta (deg)", "phi (deg)", "gamma (deg)", "p_x in T (m)", "p_y in T (m)",
                  "p_z in T (m)"]
        fig, axes = plt.subplots(2, 3, figsize=(11, 5), sharex=True)
        for k, ax in enumerate(axes.ravel()):
            ax.plot(t, np.degrees(x[:, k]) if k < 3 else x[:, k], lw=1.5)
            for tk, style in ((task.t_catch, "--"), (task.t_catch + scenario.plan.hold_s, ":"),
                              (task.t_release, "-.")):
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
        """),
        _md("""
        ## 4. The diagram

        `build_catch_diagram` wires the plant (arm with its PD actuators, ball, bin, room) and
        scene graph to the ball sensor and predictor, the trajectory source, the grasp
        sequencer, a contact monitor and loggers. Below: its systems with their ports, the
        connections, and the start of its Graphviz description (not rendered here).
        """),
        _code("""
        built = build_catch_diagram(scenario)
        diagram = built.diagram
        rows = []
        for system in diagram.GetSystems():
            inputs = [system.get_input_port(i).get_name() for i in range(system.num_input_ports())]
            outputs = [system.get_output_port(i).get_name()
                       for i in range(system.num_output_ports())]
            if len(inputs) + len(outputs) > 8:  # the plant: too many to list
                inputs = inputs[:3] + [f"... ({len(inputs)} in all)"]
                outputs = outputs[:3] + [f"... ({len(outputs)} in all)"]
            rows.append([system.get_name(), type(system).__name__, ", ".join(inputs) or "-",
                         ", ".join(outputs) or "-"])
        display(Markdown(markdown_table(["system", "type", "inputs", "outputs"], rows)))

        connections = sorted(
            f"{src.get_name()}.{src.get_output_port(int(o)).get_name()} -> "
            f"{dst.get_name()}.{dst.get_input_port(int(i)).get_name()}"
            for (dst, i), (src, o) in diagram.connection_map().items())
        print(f"{len(connections)} connections:")
        print("\\n".join("  " + c for c in connections))

        dot = diagram.GetGraphvizString(max_depth=1)
        print(f"\\nGraphviz ({len(dot)} characters), the start of it:\\n{dot[:1200]}\\n...")
        """),
        _md("""
        ## 5. The simulation

        By hand first: a `Simulator` on the built diagram, the arm at home with the hand open,
        the ball at its initial state; advance for the thesis's 2.2 s or until the ball has
        settled in the bin; then `measure` turns the logs into a result. The diagram's
        trajectory source made the same plan as above.
        """),
        _code("""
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
        record = built.trajectory_source.record(built.trajectory_source.GetMyContextFromRoot(
            context))
        print(f"the diagram planned at t = {record.planned_at:.3f} s for t_catch = "
              f"{record.plan.task.t_catch:.4f} s; same joint path as above: "
              f"{np.allclose(record.plan.joints.q, plan.joints.q)}")
        print("verdict by hand:", by_hand.result.verdict)
        """),
        _md("`run_catch` does all of this in one call:"),
        _code("""
        run = run_catch(scenario, throw)
        result = run.result
        print(format_result(result))
        assert result.verdict == by_hand.result.verdict
        assert math.isclose(result.max_position_error_mm, by_hand.result.max_position_error_mm,
                            rel_tol=1e-6)
        """),
        _md("""
        ## 6. Figures

        Palm position and orientation errors (actual - desired) and the actuator torques, over
        the whole run and around the impact (cf. the thesis's Figs. 6.15-6.20).
        """),
        _code("""
        for png in plot_catch(run, OUT / "plots"):
            display(Image(filename=str(png)))
        """),
        _md("""
        The ball's path against the palm's (the palm frame's origin, from the logged joint
        positions): the palm moves up to the catch point on the plane y_W = 0.35 m, meets the
        ball there, and carries it to the bin.
        """),
        _code("""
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
        ax.plot(p_desired[:, 0], p_desired[:, 2], color="k", ls=":", lw=1,
                label="palm (planned)")
        ax.scatter(crossing.p_WBall[0], crossing.p_WBall[2], color="tab:red", s=40, zorder=3,
                   label="predicted catch")
        ax.scatter(p_palm[i_release, 0], p_palm[i_release, 2], color="tab:purple", s=40,
                   zorder=3, label="release")
        ax.set(xlabel="x_W (m)", ylabel="z_W (m)",
               title="Front view (the thrower's): home -> catch -> bin", xlim=(-0.05, 0.45))
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)

        ax = fig.add_subplot(2, 2, 4)
        ax.plot(t_log, 1e3 * np.linalg.norm(p_ball - p_palm, axis=1), color="tab:blue")
        ax.axvline(crossing.time, color="k", ls="--", lw=0.8, label="catch")
        ax.axvline(t_log[i_release], color="k", ls=":", lw=0.8, label="release")
        ax.set(xlabel="time (s)", ylabel="mm", yscale="log",
               title="Distance from the palm frame's origin to the ball's centre")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        show(fig)

        print(f"at t_catch: ball {p_ball[i_catch]}, palm {p_palm[i_catch]}, "
              f"{1e3 * np.linalg.norm(p_ball[i_catch] - p_palm[i_catch]):.1f} mm apart")
        """),
    ]


# ---------------------------------------------------------------------------------------------
# 03: the grid and its table.


def grid() -> list:
    return [
        _md("""
        # 03 The grid and its table

        The thesis's 30 throws (chapter 6): targets x in {0, 0.1, 0.2, 0.3, 0.4} m and heights
        h in {0, 0.07, ..., 0.35} m on the catch plane, test number 6 i + j + 1. They run in
        parallel with `run_batch` (a local process pool, one process per core), each result
        appended to `results.csv` as it finishes; `write_report` then writes `summary.json`,
        `report.md` and the figures, and returns the table that sets catchbot's figures beside
        the thesis's (section 6.3).

        In quick mode (`CATCHBOT_NOTEBOOK_QUICK=1`, as the tests run it) only the first two
        throws run, on one worker: the same steps on a tenth of the work, so the table's
        figures are not the grid's.
        """),
        _setup("03_grid"),
        _code("""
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
        display(Markdown(markdown_table(
            ["test", "target (x, h) m", "p_WBall0 (m)", "v_WBall0 (m/s)"],
            [[t.test, t.throw.target, np.round(t.throw.p_WBall, 3), np.round(t.throw.v_WBall, 3)]
             for t in throws])))
        """),
        _code("""
        start = time.perf_counter()
        rows = run_batch(throws, scenario, out_dir, workers=workers, progress=False)
        wall = time.perf_counter() - start
        print(f"{len(rows)} throws in {wall:.1f} s of wall time")
        summary = write_report(rows, out_dir, scenario, wall_time_s=wall, workers=workers)
        print("verdicts:", summary["verdicts"])
        for error in summary["errors"]:
            print(f"test {error['test']}: {error['error']}")
        """),
        _md("## The table: catchbot beside the thesis"),
        _code("""
        display(Markdown(summary["table_markdown"]))
        """),
        _md("Per throw (from `results.csv`):"),
        _code("""
        def cell(row, key, fmt):
            value = row.get(key)
            return format(float(value), fmt) if value not in (None, "", "None") else "-"


        display(Markdown(markdown_table(
            ["test", "target x", "target h", "verdict", "max pos. err. (mm)",
             "mean pos. err. (mm)", "max orient. err. (deg)", "catch shortfall (deg)",
             "wall (s)"],
            [[r["test"], r["target_x"], r["target_h"], r["verdict"],
              cell(r, "max_position_error_mm", ".1f"), cell(r, "mean_position_error_mm", ".2f"),
              cell(r, "max_orientation_error_deg", ".2f"),
              cell(r, "catch_orientation_shortfall_deg", ".1f"), cell(r, "wall_time_s", ".1f")]
             for r in rows])))
        """),
        _md("""
        ## Figures

        Position and orientation errors per test (cf. Figs. 6.21 and 6.22), peak torques, and
        the throws on the catch plane by verdict.
        """),
        _code("""
        for name in ("position_error_per_test.png", "orientation_error_per_test.png",
                     "peak_torques.png", "verdict_map.png"):
            display(Image(filename=str(out_dir / name)))
        print("files:", sorted(p.name for p in out_dir.iterdir()))
        """),
    ]


def camera_catch() -> list:
    return [
        _md("""
        # 04 A catch seen by a camera, in air

        The thesis measures the ball once, exactly, at the throw, in a vacuum. Here the ball flies
        in air (quadratic drag, `catchbot.drag`) and a camera reports its position only: at
        100 Hz, 30 ms late, with 5 mm of noise per axis (`--scenario Camera`). A Kalman filter
        that knows the drag (`catchbot.estimation`) turns the measurements into the ball's
        state and its covariance; the arm plans once the predicted catch point is sure to
        20 mm and re-plans whenever it moves by more than 5 mm.

        1. the filter alone on a recorded noisy flight: its errors against the truth (the drag
           flight solved without a time step) inside its own 3-sigma bounds, and what the
           vacuum model's filter gets wrong;
        2. one catch in the Drake diagram (`run_catch`): the predictions the arm followed, and
           their error against the time left to the catch.
        """),
        _setup("04_camera_catch"),
        _code("""
        from catchbot.ballistics import thesis_throw
        from catchbot.contact import BALL_RADIUS
        from catchbot.drag import DragConfig
        from catchbot.estimation import FlightModel, noisy_flight, predicted_crossing, track

        MASS = 0.12  # kg, sdf/ball.sdf
        air = DragConfig(enabled=True)
        p0, v0 = thesis_throw(0.2, 0.14)
        times, z, truth, v_truth, t_cross, p_cross = noisy_flight(
            p0, v0, MASS, BALL_RADIUS, air, seed=3, sigma=0.005, rate_hz=100.0, lead_s=0.05)
        models = {"drag": FlightModel(k=air.k(MASS, BALL_RADIUS)), "vacuum": FlightModel(k=0.0)}
        beliefs = {name: track(times, z, 0.005, model) for name, model in models.items()}
        print(f"{len(times)} measurements; the ball crosses the plane at {t_cross:.3f} s, "
              f"at {np.round(p_cross, 4)} m")
        """),
        _md("""
        ## The filter converging

        Position and velocity errors of the drag-aware filter (per axis) against the true
        flight, with the filter's own 3-sigma bounds: the errors stay inside them and shrink
        as measurements come in.
        """),
        _code("""
        est = beliefs["drag"]
        t_est = np.array([b.t for b in est])
        index = np.searchsorted(times, t_est)
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for ax, part, true, unit in ((axes[0], slice(0, 3), truth, "mm"),
                                     (axes[1], slice(3, 6), v_truth, "mm/s")):
            for k, name in enumerate("xyz"):
                err = np.array([b.x[part][k] for b in est]) - true[index, k]
                sigma = np.sqrt([b.P[part, part][k, k] for b in est])
                line, = ax.plot(t_est, 1e3 * err, lw=1, label=f"{name} error")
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
        """),
        _md("""
        ## What the drag term buys

        The crossing each filter predicts after each measurement, against the true crossing.
        Without the drag term the filter believes in a parabola: it predicts the ball higher
        and earlier than it arrives (in all, 2.8 cm and 5.5 ms for this throw), by less as the
        flight left to predict shrinks. One flight is one draw of the noise; over 20 seeds
        `python benchmarks/air_and_camera.py` prints how far off each filter is 0.3 s ahead.
        """),
        _code("""
        fig, ax = plt.subplots(figsize=(8, 4))
        for name, model in models.items():
            errors = [1e3 * np.linalg.norm(predicted_crossing(b, model, 0.35)[1] - p_cross)
                      for b in beliefs[name][3:]]
            ax.semilogy(t_cross - t_est[3:], errors, lw=1.2, label=f"{name} model")
        ax.axhline(10.0, color="r", ls=":", lw=0.8, label="10 mm")
        ax.invert_xaxis()
        ax.set(xlabel="time left to the crossing (s)", ylabel="predicted crossing error (mm)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        show(fig)
        """),
        _md("""
        ## One catch in the diagram

        The same kind of throw in the Drake diagram: `BallCamera` -> `BallFilter` ->
        `CatchTrajectorySource` (re-planning) -> the plant, with air drag on the ball (its
        floating joint's damping, `JointDampingDrag`). The run reports how many re-plans the
        arm made, and how far the prediction was off 0.5, 0.3 and 0.1 s before the contact.
        """),
        _code("""
        from catchbot.experiment import Throw, run_catch
        from catchbot.plots import plot_prediction_error
        from catchbot.scenario import load_scenario

        scenario = load_scenario("Camera")
        run = run_catch(scenario, Throw.at_target(0.2, 0.14))
        r = run.result
        print(f"verdict {r.verdict}, first touch {r.first_touch}, {r.replans} re-plans, "
              f"{r.wall_time_s:.1f} s of wall time")
        print("prediction error by lead (mm):",
              {k: round(v, 1) for k, v in r.prediction_error_by_lead_mm.items()})
        print(f"the last plan's catch point was {r.catch_prediction_error_mm:.1f} mm from the "
              f"ball then")
        path = plot_prediction_error(run, OUT / "prediction_error.png")
        display(Image(filename=str(path)))
        """),
        _md("""
        Where on the catch plane the filter put the catch, prediction by prediction (the
        colour is the time it was made), against where the ball crossed; the first one handed
        on is the one whose deviation fell under 20 mm.
        """),
        _code("""
        points = np.array([c.p_W for c in run.predictions])
        made = np.array([c.made_at for c in run.predictions])
        fig, ax = plt.subplots(figsize=(6, 5))
        sc = ax.scatter(1e3 * points[:, 0], 1e3 * points[:, 2], c=made, s=12, cmap="viridis")
        ax.plot(1e3 * run.crossing[1][0], 1e3 * run.crossing[1][2], "r+", ms=14, mew=2,
                label="where the ball crossed")
        fig.colorbar(sc, label="made at (s)")
        ax.set(xlabel="x_W (mm)", ylabel="z_W (mm)", aspect="equal",
               title="The filter's predicted catch points")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        show(fig)
        """),
    ]


def region_map() -> list:
    return [
        _md("""
        # 05 Where can it catch? A map of the catchable region

        `catchbot region` throws thousands of balls from a stated distribution (launched 2-4 m in
        front of the shoulder, up to 1 m to either side, from the hip to above the head, at
        3-9 m/s, aimed past the arm's reach on every side) and records each verdict in
        `region.csv`. This notebook loads such a map and shows it: the catch rate over where
        the ball crosses the catch plane, over the launch point, over speed and elevation, and
        where the failures are by verdict.

        It loads `catchbot_out/region/` (made by `catchbot region`, e.g. `catchbot region
        --scenario Camera --throws 1000`) when it is there, and otherwise the map the README
        shows, shipped in `docs/region_path_thesis_speed_lead0/` (2,000 throws at the thesis's
        5.2 m/s, the catch point on the path: `catchbot region --scenario Camera --speed-range
        5.2 5.2 --catch-point path --throws 2000`, about 1.5 h on two cores). In quick mode, as
        the tests run it, it runs a map of 4 throws instead.
        """),
        _setup("05_region"),
        _code("""
        import csv
        import json

        from catchbot.region import RegionMap, region_throws, region_rows, write_region

        made = REPO / "catchbot_out" / "region"
        if QUICK:
            from catchbot.batch import run_batch
            from catchbot.scenario import load_scenario

            folder = OUT / "region"
            throws = region_throws(4, seed=0)
            rows = run_batch(throws, load_scenario(), folder, workers=1, progress=False)
            write_region(region_rows(rows, throws, k=0.0), folder)
        elif (made / "region.csv").exists():
            folder = made
        else:
            folder = REPO / "docs" / "region_path_thesis_speed_lead0"
        # (A shipped map keeps verdicts.csv, region.csv's columns that the maps need.)
        table = next(folder / name for name in ("region.csv", "verdicts.csv")
                     if (folder / name).exists())
        with table.open() as f:
            region = RegionMap(list(csv.DictReader(f)))
        summary = json.loads((folder / "summary.json").read_text())
        print(f"map in {folder}")
        display(Markdown(markdown_table(
            ["throws", "caught", "catch rate", "area at >= 95 % (m^2)",
             "+ cells of < 5 throws at >= 95 % (m^2)", "verdicts"],
            [[summary["throws"], summary["caught"], f"{summary['catch_rate']:.2f}",
              f"{summary['area_m2_at_95']:.2f}",
              f"{region.area_m2(too_few=True):.2f}", summary["verdicts"]]])))
        """),
        _md("""
        ## The catch rate where the ball crosses the catch plane

        0.1 m cells with 5 or more throws (faded: fewer, whose rate the area does not count); the
        dashed box is the thesis's 0.4 x 0.35 m window.
        """),
        _code("""
        from catchbot.plots import plot_region

        for path in plot_region(region, OUT):
            display(Image(filename=str(path)))
        """),
        _md("""
        ## The cells, as numbers

        The best-covered cells of the plane (x, h at the cell's lower corner), their throws and
        their catch rate.
        """),
        _code("""
        cells = sorted(region.cells().items(), key=lambda item: -item[1][0])[:12]
        display(Markdown(markdown_table(
            ["cell x (m)", "cell h (m)", "throws", "caught", "rate"],
            [[f"{i * region.cell_m:.1f}", f"{j * region.cell_m:.1f}", n, c, f"{c / n:.2f}"]
             for (i, j), (n, c) in cells])))
        """),
    ]


NOTEBOOKS = {
    "01_arm_and_kinematics.ipynb": arm_and_kinematics,
    "02_one_catch.ipynb": one_catch,
    "03_grid.ipynb": grid,
    "04_camera_catch.ipynb": camera_catch,
    "05_region.ipynb": region_map,
}


def build_notebook(name: str) -> nbformat.NotebookNode:
    """The notebook `name` (a key of NOTEBOOKS), without outputs, with stable cell ids."""
    nb = new_notebook(
        metadata={
            "kernelspec": dict(KERNELSPEC),
            "language_info": {"name": "python"},
        }
    )
    nb.cells = NOTEBOOKS[name]()
    stem = name.removesuffix(".ipynb")
    for k, cell in enumerate(nb.cells):
        cell["id"] = f"{stem[:2]}-cell-{k:02d}"
    nbformat.validate(nb)
    return nb


def notebook_text(name: str) -> str:
    """The notebook as it is written to disk."""
    return nbformat.writes(build_notebook(name)) + "\n"


def write_notebooks(out_dir: Path = NOTEBOOKS_DIR) -> list[Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name in NOTEBOOKS:
        path = out_dir / name
        path.write_text(notebook_text(name), encoding="utf-8")
        written.append(path)
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--out",
        type=Path,
        default=NOTEBOOKS_DIR,
        help=f"folder to write to (default {NOTEBOOKS_DIR})",
    )
    parser.add_argument(
        "--check", action="store_true", help="write nothing; exit 1 if a notebook in --out differs"
    )
    args = parser.parse_args(argv)
    if args.check:
        stale = [
            name
            for name in NOTEBOOKS
            if not (args.out / name).exists()
            or (args.out / name).read_text(encoding="utf-8") != notebook_text(name)
        ]
        for name in stale:
            print(
                f"{args.out / name} is not up to date; run tools/make_notebooks.py", file=sys.stderr
            )
        return 1 if stale else 0
    for path in write_notebooks(args.out):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
