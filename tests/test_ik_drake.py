"""The thesis's IK against Drake's InverseKinematics on the same model (sdf/catchbot_arm.sdf)."""

import numpy as np
import pytest
from pydrake.math import RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import Solve

from catchbot.arm_model import model_path
from catchbot.ballistics import plane_crossing, thesis_throw
from catchbot.kinematics import (
    JOINT_NAMES,
    Q_HOME,
    WIDE_JOINT_LIMITS,
    IkConfig,
    forward_kinematics,
    pose_error,
    solve_ik,
)
from catchbot.planning import catch_pose, plan_catch, thesis_plan
from catchbot.prediction import PredictedCatch

#: The thesis's catch-pose rule, roll and all (section 5.2.2).
THESIS_RULE = thesis_plan()


@pytest.fixture(scope="module")
def arm():
    """The SDF's arm with the wide joint ranges the thesis's catch poses need (the SDF's own
    are the human arm's)."""
    plant = MultibodyPlant(0.0)
    instance = Parser(plant).AddModels(model_path("catchbot_arm.sdf"))[0]
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("arm_base", instance))
    for name, lo, hi in zip(JOINT_NAMES, WIDE_JOINT_LIMITS.lower, WIDE_JOINT_LIMITS.upper):
        plant.GetJointByName(name, instance).set_position_limits([lo], [hi])
    plant.Finalize()
    return plant, instance


def drake_ik(plant, instance, X_TP, q_seed):
    """Drake's InverseKinematics: the palm frame at X_TP (in arm_base), digits fixed."""
    ik = InverseKinematics(plant)
    base = plant.GetFrameByName("arm_base", instance)
    palm = plant.GetFrameByName("palm_frame", instance)
    p = X_TP[:3, 3]
    ik.AddPositionConstraint(palm, np.zeros(3), base, p - 1e-6, p + 1e-6)
    ik.AddOrientationConstraint(palm, RotationMatrix(), base, RotationMatrix(X_TP[:3, :3]), 1e-6)
    q = ik.q()
    prog = ik.prog()
    index = [plant.GetJointByName(j, instance).position_start() for j in JOINT_NAMES]
    q0 = np.zeros(plant.num_positions())
    q0[index] = q_seed
    arm_vars = q[index]
    prog.AddQuadraticErrorCost(np.eye(6), q_seed, arm_vars)
    others = [i for i in range(plant.num_positions()) if i not in index]
    prog.AddBoundingBoxConstraint(0.0, 0.0, q[others])  # digits straight
    prog.SetInitialGuess(q, q0)
    result = Solve(prog)
    return result.is_success(), result.GetSolution(q)[index]


def test_drake_ik_and_the_robust_ik_agree_on_random_reachable_poses(arm):
    plant, instance = arm
    rng = np.random.default_rng(7)
    lo, hi = np.array(WIDE_JOINT_LIMITS.lower), np.array(WIDE_JOINT_LIMITS.upper)
    checked = 0
    for _ in range(20):
        q_true = lo + 0.1 + (hi - lo - 0.2) * rng.random(6)
        if np.linalg.svd(_jac(q_true))[1][-1] < 0.05:
            continue
        X = forward_kinematics(q_true)
        seed = q_true + rng.normal(scale=0.1, size=6)
        ours = solve_ik(X, seed, IkConfig(method="robust"), WIDE_JOINT_LIMITS)
        ok, q_drake = drake_ik(plant, instance, X, seed)
        assert ours.success and ok
        assert max(pose_error(forward_kinematics(q_drake), X)) < 1e-5
        # Same pose from a nearby seed: the same solution branch.
        np.testing.assert_allclose(ours.q, q_drake, atol=1e-3)
        checked += 1
    assert checked >= 10


def _jac(q):
    from catchbot.kinematics import geometric_jacobian

    return geometric_jacobian(q)


@pytest.mark.parametrize("x,h", [(0.0, 0.0), (0.2, 0.14), (0.4, 0.21), (0.1, 0.35)])
def test_drake_ik_reaches_the_thesis_catch_poses_like_ours(arm, x, h):
    plant, instance = arm
    c = plane_crossing(*thesis_throw(x, h))
    plan = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        THESIS_RULE,
        limits=WIDE_JOINT_LIMITS,
    )
    q_ours = plan.joints.q[int(round(c.time / 1e-3))]
    X = catch_pose(c.p_WBall, c.v_WBall)
    ok, q_drake = drake_ik(plant, instance, X, q_ours + 0.05)
    assert ok
    np.testing.assert_allclose(q_drake, q_ours, atol=1e-3)


def test_drake_ik_also_finds_the_corner_catch_pose_out_of_reach(arm):
    """(0.4, 0.35): the exact catch pose is out of this arm's reach (our planner turns the palm
    15 deg); Drake's IK, asked for it exactly, agrees that it cannot."""
    plant, instance = arm
    c = plane_crossing(*thesis_throw(0.4, 0.35))
    X = catch_pose(c.p_WBall, c.v_WBall)
    plan = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        THESIS_RULE,
        limits=WIDE_JOINT_LIMITS,
    )
    for seed in (Q_HOME, plan.joints.q[int(round(c.time / 1e-3))]):
        ok, _ = drake_ik(plant, instance, X, seed)
        assert not ok
