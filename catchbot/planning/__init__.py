"""Catch planning (thesis section 5.2.2-5.2.3): the catch pose, the task-space cubics to it and
to the drop pose, the joint-space cubics, and the search over the palm's rolls and the points of
the ball's predicted path. Pure math on numpy, scipy and Drake's PiecewisePolynomial; no systems.

Poses of the palm frame P are 4x4 arrays in the thesis frame T (``arm_base``), since the thesis
interpolates the ZXZ Euler angles of R_TP; inputs about the ball are in the world W.

    config       PlanConfig, thesis_plan, arm_times
    task_path    TaskPlan, plan_task_path, JointPath, TaskPathFollower, track_task_path
    plan         CatchPlan (frozen: complete when made)
    poses        catch_rotation, catch_pose, the configurations that reach a pose
    cushion      Cushion, cushion_motion
    joint_path   the joint-space cubics, the shoulder's ranges along a path
    search       plan_catch, plan_along_path, path_candidates, the re-plans
"""

from catchbot.planning.config import (
    CATCH_POINTS,
    PATH_SPACES,
    ROLL_CHOICES,
    PlanConfig,
    arm_times,
    thesis_plan,
)
from catchbot.planning.cushion import Cushion, cushion_motion
from catchbot.planning.joint_path import (
    SHOULDER_TOLERANCE_DEG,
    path_shoulder_excess_deg,
)
from catchbot.planning.plan import CatchPlan
from catchbot.planning.poses import (
    catch_pose,
    catch_rotation,
    drop_task,
    ik_seeds,
    nearest_facing_configuration,
    nearest_reachable_pose,
)
from catchbot.planning.search import (
    COMFORT_REACH_M,
    PATH_MIN_Y_M,
    path_candidates,
    plan_along_path,
    plan_catch,
    replan_joint_space,
    replan_task_space,
)
from catchbot.planning.task_path import (
    JointPath,
    TaskPathFollower,
    TaskPlan,
    plan_task_path,
    track_task_path,
)

__all__ = [
    "CATCH_POINTS",
    "COMFORT_REACH_M",
    "PATH_MIN_Y_M",
    "PATH_SPACES",
    "ROLL_CHOICES",
    "SHOULDER_TOLERANCE_DEG",
    "CatchPlan",
    "Cushion",
    "JointPath",
    "PlanConfig",
    "TaskPathFollower",
    "TaskPlan",
    "arm_times",
    "catch_pose",
    "catch_rotation",
    "cushion_motion",
    "drop_task",
    "ik_seeds",
    "nearest_facing_configuration",
    "nearest_reachable_pose",
    "path_candidates",
    "path_shoulder_excess_deg",
    "plan_along_path",
    "plan_catch",
    "plan_task_path",
    "replan_joint_space",
    "replan_task_space",
    "thesis_plan",
    "track_task_path",
]
