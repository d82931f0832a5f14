"""Pictures of the arm, headless: Drake's VTK renderer, or a matplotlib sketch of the DH chain."""

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.image import imsave
from pydrake.geometry import ClippingRange, ColorRenderCamera, Meshcat, RenderCameraCore
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.sensors import CameraInfo

from catchbot.kinematics import Q_HOME, R_W_T, dh_frames
from catchbot.scenario import Scenario
from catchbot.scene import build_held_scene


def _scene(q_arm=Q_HOME, meshcat=None):
    """The default scene (arm, ball in the bin, room) held at the arm pose q_arm, with a VTK
    renderer."""
    held = build_held_scene(Scenario(), q_arm, meshcat=meshcat, renderer=True)
    return held.diagram, held.scene.plant, held.scene.scene_graph, held.context


def render_vtk(out: Path, q_arm=Q_HOME, width: int = 960, height: int = 720) -> None:
    """A colour image of the scene from the front right, written as PNG."""
    diagram, plant, scene_graph, context = _scene(q_arm)
    core = RenderCameraCore(
        "vtk",
        CameraInfo(width, height, np.radians(45.0)),
        ClippingRange(0.05, 20.0),
        RigidTransform(),
    )
    camera = ColorRenderCamera(core, False)
    eye = np.array([0.95, 1.0, 0.15])
    target = np.array([0.1, 0.12, -0.38])
    X_WC = RigidTransform(_look_at(eye, target), eye)
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    image = query.RenderColorImage(camera, scene_graph.world_frame_id(), X_WC)
    imsave(str(out), np.array(image.data)[:, :, :3])


def _look_at(eye, target):
    """R_WC of a camera at eye looking at target (Drake cameras: +z forward, +y down)."""
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return RotationMatrix(np.column_stack([x, y, z]))


def render_matplotlib(out: Path, q_arm=Q_HOME) -> None:
    """A sketch of the DH chain (joint origins and the palm frame) in W."""
    frames = [np.block([[R_W_T, np.zeros((3, 1))], [0, 0, 0, 1]]) @ F for F in dh_frames(q_arm)]
    p = np.array([F[:3, 3] for F in frames])
    fig = Figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(p[:, 0], p[:, 1], p[:, 2], "o-", color="tab:grey", lw=4)
    palm = frames[-1]
    for axis, colour in zip(range(3), ("r", "g", "b")):
        tip = palm[:3, 3] + 0.08 * palm[:3, axis]
        ax.plot(*np.column_stack([palm[:3, 3], tip]), color=colour, lw=2)
    ax.set_xlabel("x_W (m)")
    ax.set_ylabel("y_W (m)")
    ax.set_zlabel("z_W (m)")
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlim(-0.3, 0.4)
    ax.set_ylim(-0.2, 0.5)
    ax.set_zlim(-0.5, 0.2)
    ax.set_title("catchbot arm, home pose (palm frame: x red, y green, z blue)")
    fig.savefig(out, dpi=120)


def draw_arm(out="arm.png", html: str | None = None, renderer: str = "vtk", q_arm=Q_HOME) -> Path:
    """Draw the arm at q_arm (the home pose) to a PNG; optionally a Meshcat static HTML too."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if renderer == "vtk":
        render_vtk(out, q_arm)
    else:
        render_matplotlib(out, q_arm)
    if html:
        meshcat = Meshcat()
        diagram, _, _, context = _scene(q_arm, meshcat=meshcat)
        diagram.ForcedPublish(context)
        Path(html).write_text(meshcat.StaticHtml())
    return out
