"""tools/studies/facing_bound.py, the bound on the planner's facing shortfall by Drake's own
InverseKinematics: its frames are catchbot's, it faces a grid throw's ball as the planner does,
and it finds nothing out of reach (negative control)."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from catchbot.ballistics import plane_crossing
from catchbot.experiment import Throw
from catchbot.kinematics import forward_kinematics, to_world
from catchbot.scenario import load_scenario

TOOL = Path(__file__).resolve().parents[1] / "tools" / "studies" / "facing_bound.py"


@pytest.fixture(scope="module")
def facing():
    spec = importlib.util.spec_from_file_location("facing_bound", TOOL)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    return tool, tool.FacingIk(load_scenario("Camera").arm_joint_limits())


def test_drakes_palm_frame_is_catchbots_palm_pose(facing):
    _, ik = facing
    rng = np.random.default_rng(3)
    for q in rng.uniform(ik.lower[ik.idx], ik.upper[ik.idx], (10, 6)):
        X = ik.palm_pose(q).GetAsMatrix4()
        np.testing.assert_allclose(X, to_world(forward_kinematics(q)), atol=1e-9)


def test_it_faces_a_grid_throws_ball_and_finds_nothing_out_of_reach(facing):
    _, ik = facing
    throw = Throw.at_target(0.2, 0.14)
    crossing = plane_crossing(np.array(throw.p_WBall), np.array(throw.v_WBall))
    p, v = crossing.p_WBall, crossing.v_WBall
    seeds = list(np.random.default_rng(0).uniform(ik.lower[ik.idx], ik.upper[ik.idx], (8, 6)))
    found = ik.solutions(p, v, seeds, shoulder=True)
    assert found and min(angle for angle, _ in found) < 0.5
    assert ik.solutions(p * (1.5 / np.linalg.norm(p)), v, seeds, shoulder=False) == []
