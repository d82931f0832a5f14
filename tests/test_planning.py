"""The catch pose rule, the task-space cubics and the IK along the 30 thesis paths (the thesis's
method, with the wide joint ranges its poses need), and the joint-space plan within the human
arm's ranges that the defaults use."""

import math

import numpy as np
import pytest

from catchbot.ballistics import plane_crossing, thesis_throw
from catchbot.kinematics import (
    HUMAN_JOINT_LIMITS,
    HUMAN_RANGES_DEG,
    Q_HOME,
    R_W_T,
    WIDE_JOINT_LIMITS,
    IkConfig,
    anatomical_angles,
    forward_kinematics,
    pose_error,
    pose_to_task,
)
from catchbot.planning import (
    PlanConfig,
    catch_pose,
    catch_rotation,
    plan_catch,
    thesis_plan,
)
from catchbot.prediction import PredictedCatch

#: The thesis's catch-pose rule, roll and all (section 5.2.2), and its task-space cubics.
THESIS_RULE = thesis_plan()
WIDE = WIDE_JOINT_LIMITS

GRID_X = [0.0, 0.1, 0.2, 0.3, 0.4]
GRID_H = [0.0, 0.07, 0.14, 0.21, 0.28, 0.35]
GRID = [(x, h) for x in GRID_X for h in GRID_H]


def test_catch_rotation_faces_the_ball_with_the_side_kept():
    v_W = np.array([0.0, -3.677, -3.677])
    R = catch_rotation(v_W)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R_W_T @ R[:, 2], -v_W / np.linalg.norm(v_W), atol=1e-12)
    np.testing.assert_allclose(R[:, 1], [-1, 0, 0], atol=1e-12)  # side vector (-1, 0, 0) in T


def test_catch_rotation_with_a_sideways_ball_keeps_the_side_as_near_as_it_can():
    R = catch_rotation([1.0, -3.0, -3.0])
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert R[:, 1] @ np.array([-1, 0, 0]) > 0.9


def test_task_path_ends_at_the_catch_and_drop_poses_with_zero_velocity():
    c = plane_crossing(*thesis_throw(0.2, 0.14))
    config = THESIS_RULE
    plan = plan_catch(Q_HOME, 0.0, PredictedCatch.from_crossing(c), config, limits=WIDE).task
    X0 = forward_kinematics(Q_HOME)
    assert max(pose_error(plan.X_TP(0.0), X0)) < 1e-12
    X_catch = catch_pose(c.p_WBall, c.v_WBall)
    for t in (c.time, c.time + 0.1, c.time + config.hold_s):  # at the catch, then held
        assert max(pose_error(plan.X_TP(t), X_catch)) < 1e-12
    assert plan.t_drop == pytest.approx(c.time + config.hold_s + config.drop_duration_s)
    # The drop pose: start Euler angles + (0.3, 0.2, -2.5), position (0.3, -0.3, -0.35) in T.
    x_drop = pose_to_task(plan.X_TP(plan.t_drop))
    np.testing.assert_allclose(x_drop[3:], [0.3, -0.3, -0.35], atol=1e-12)
    expected = pose_to_task(X0)[:3] + [0.3, 0.2, -2.5]
    np.testing.assert_allclose(np.angle(np.exp(1j * (x_drop[:3] - expected))), 0, atol=1e-12)
    assert max(pose_error(plan.X_TP(plan.t_drop + 5.0), plan.X_TP(plan.t_drop))) < 1e-12
    for t in (0.0, c.time, c.time + config.hold_s, plan.t_drop):
        np.testing.assert_allclose(plan.path.EvalDerivative(t, 1).ravel(), 0, atol=1e-9)
    # A cubic: half way, each component is half way (the profile is symmetric).
    mid = plan.path.value(c.time / 2).ravel()
    ends = (plan.path.value(0.0).ravel() + plan.path.value(c.time).ravel()) / 2
    np.testing.assert_allclose(mid, ends, atol=1e-12)


@pytest.mark.parametrize("x,h", GRID)
def test_every_thesis_catch_is_reached_by_ik_at_1khz_within_the_limits(x, h):
    c = plane_crossing(*thesis_throw(x, h))
    plan = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        THESIS_RULE,
        IkConfig(method="robust"),
        dt=1e-3,
        limits=WIDE,
    )
    assert plan.success, (plan.joints.status, plan.joints.failed_at)
    q = plan.joints.q
    assert len(q) == round(plan.task.t_drop / 1e-3) + 1
    assert all(WIDE.contains(qi) for qi in q)
    for i in range(0, len(q), 50):  # every step converged: the palm is on the path
        dp, dr = pose_error(forward_kinematics(q[i]), plan.task.X_TP(plan.joints.times[i]))
        assert dp <= 2.5e-4 and dr <= 2.5e-4
    # Continuous: no jump to another IK branch (that would be a step of a radian or more).
    assert np.abs(np.diff(q, axis=0)).max() < 0.2
    i_catch = int(round(c.time / 1e-3))
    dp, dr = pose_error(forward_kinematics(q[i_catch]), plan.task.X_TP_catch)
    assert dp <= 2.5e-4
    if (x, h) in [(0.4, 0.28), (0.4, 0.35)]:
        # Out of this arm's reach with the rule's exact orientation: the palm goes to the
        # point, turned as little as the arm allows (measured: 2.2 and 15.1 deg).
        assert 0.0 < plan.orientation_shortfall < math.radians(20)
    else:
        assert plan.orientation_shortfall == 0.0
        assert max(pose_error(plan.task.X_TP_catch, catch_pose(c.p_WBall, c.v_WBall))) < 1e-12


@pytest.mark.parametrize("x,h", [(0.0, 0.0), (0.2, 0.14), (0.4, 0.0)])
def test_thesis_ik_follows_the_path_too(x, h):
    c = plane_crossing(*thesis_throw(x, h))
    plan = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        THESIS_RULE,
        IkConfig(method="thesis"),
        dt=1e-3,
        limits=WIDE,
    )
    assert plan.success, (plan.joints.status, plan.joints.failed_at)


def test_a_roll_turns_the_palm_about_its_normal_only():
    v = [0.0, -3.68, -3.68]
    R0, R = catch_rotation(v), catch_rotation(v, roll=math.radians(35.0))
    np.testing.assert_allclose(R[:, 2], R0[:, 2], atol=1e-15)  # the same normal
    assert R[:, 1] @ R0[:, 1] == pytest.approx(math.cos(math.radians(35.0)))
    assert np.linalg.det(R) == pytest.approx(1.0)


def test_the_planner_takes_the_first_roll_whose_whole_path_is_reachable():
    """roll_choice "first": at the centre the 35 deg roll is reachable and taken; at the grid's
    corner (0.4, 0) its drop is not, and the thesis's roll (0) is taken instead."""
    config = PlanConfig(path_space="task", catch_rolls_deg=[35.0, 0.0], roll_choice="first")
    for (x, h), roll in (((0.2, 0.14), 35.0), ((0.4, 0.0), 0.0)):
        c = plane_crossing(*thesis_throw(x, h))
        plan = plan_catch(Q_HOME, 0.0, PredictedCatch.from_crossing(c), config, limits=WIDE)
        assert plan.success and plan.roll_deg == roll
        expected = catch_pose(c.p_WBall, c.v_WBall, roll=math.radians(roll))
        assert max(pose_error(plan.task.X_TP_catch, expected)) < 1e-12
    only = PlanConfig(path_space="task", catch_rolls_deg=[35.0], roll_choice="first")
    c = plane_crossing(*thesis_throw(0.4, 0.0))  # negative control: no fallback
    assert not plan_catch(Q_HOME, 0.0, PredictedCatch.from_crossing(c), only, limits=WIDE).success


def _within_human_ranges(q, margin_deg=1e-6):
    angles = anatomical_angles(q)
    return all(
        lo - margin_deg <= angles[k] <= hi + margin_deg for k, (lo, hi) in HUMAN_RANGES_DEG.items()
    )


@pytest.mark.parametrize("x,h", [(0.2, 0.14), (0.0, 0.0), (0.4, 0.35), (0.1, 0.07)])
def test_the_default_plan_faces_the_ball_within_human_ranges_and_clear_of_the_arm(x, h):
    """The joint-space plan: at the catch the palm is at the catch point, every joint is within
    the human arm's ranges (measured on the geometry, anatomical_angles), the ball's path keeps
    min_clearance_m from the arm's links, and the cubics start and end at rest."""
    from catchbot.clearance import ArmClearance

    clearance = ArmClearance()
    c = plane_crossing(*thesis_throw(x, h))
    config = PlanConfig()
    plan = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        config,
        limits=HUMAN_JOINT_LIMITS,
        clearance=clearance.path_clearance,
    )
    assert plan.success
    q = plan.trajectory()
    q_catch = q.value(c.time).ravel()
    X = forward_kinematics(q_catch)
    np.testing.assert_allclose(R_W_T @ X[:3, 3], c.p_WBall, atol=2.5e-4)
    assert all(_within_human_ranges(qi) for qi in plan.joints.q[::25])
    assert all(HUMAN_JOINT_LIMITS.contains(qi, 1e-9) for qi in plan.joints.q)
    assert plan.clearance_m >= config.min_clearance_m
    # The measured clearance is the arm's: recomputed from the plan, the same.
    assert clearance.path_clearance(q, c.time, c.p_WBall, c.v_WBall) == plan.clearance_m
    # How far the palm's normal is from facing the ball (the shortfall) is what it says.
    facing = math.acos(
        np.clip(-(R_W_T @ X[:3, 2]) @ c.v_WBall / np.linalg.norm(c.v_WBall), -1.0, 1.0)
    )
    assert facing == pytest.approx(plan.orientation_shortfall, abs=1e-3)
    for t in (0.0, c.time, c.time + config.hold_s, plan.task.t_drop):
        np.testing.assert_allclose(q.EvalDerivative(t, 1).ravel(), 0.0, atol=1e-9)


def test_the_thesis_rule_needs_a_wrist_no_human_has():
    """Negative control of the human ranges: at the grid's centre the thesis's catch pose (its
    roll, the palm facing the ball) folds the wrist back past 90 deg; within the human ranges
    the same roll cannot face the ball (the planner turns the roll instead)."""
    c = plane_crossing(*thesis_throw(0.2, 0.14))
    wide = plan_catch(Q_HOME, 0.0, PredictedCatch.from_crossing(c), THESIS_RULE, limits=WIDE)
    q = wide.joints.q[int(round(c.time / 1e-3))]
    assert wide.orientation_shortfall == 0.0
    assert anatomical_angles(q)["wrist_extension"] > 90.0  # measured: 142 deg
    assert not _within_human_ranges(q)
    rule_in_human = PlanConfig(catch_rolls_deg=[0.0], roll_choice="first")
    human = plan_catch(
        Q_HOME,
        0.0,
        PredictedCatch.from_crossing(c),
        rule_in_human,
        limits=HUMAN_JOINT_LIMITS,
    )
    assert human.orientation_shortfall > math.radians(20.0)  # measured: 68 deg


def _thesis_task_path(x=0.2, h=0.14, t0=0.0, q_start=Q_HOME, p_offset=(0.0, 0.0, 0.0)):
    from catchbot.planning import drop_task, plan_task_path

    c = plane_crossing(*thesis_throw(x, h))
    x_start = pose_to_task(forward_kinematics(q_start))
    X_catch = catch_pose(c.p_WBall + np.asarray(p_offset), c.v_WBall)
    return c, plan_task_path(
        t0, x_start, c.time, X_catch, drop_task(x_start, THESIS_RULE), THESIS_RULE
    )


def test_the_follower_solves_the_path_step_by_step_as_appendix_a_does():
    """planning.TaskPathFollower, asked for times in a scrambled order, solves only up to the
    latest asked, and its steps are Appendix A's to the bit (written out here: at each control
    step one IK solve from the last step's solution; a hold, the same target, keeps it);
    between the steps it is Drake's first-order hold of them (PiecewisePolynomial), to the bit."""
    from pydrake.trajectories import PiecewisePolynomial

    from catchbot.kinematics import solve_ik
    from catchbot.planning import TaskPathFollower, track_task_path

    _, task = _thesis_task_path()
    ik = IkConfig(method="robust")
    steps = np.arange(int(round(task.t_drop / 1e-3)) + 1) * 1e-3
    q, qs, targets = Q_HOME, [], []
    for t in steps:
        X_d = task.X_TP(t)
        if not (targets and np.array_equal(X_d, targets[-1])):
            result = solve_ik(X_d, q, ik, WIDE)
            assert result.success
            q = result.q
        qs.append(q)
        targets.append(X_d)
    qs = np.array(qs)
    reference = PiecewisePolynomial.FirstOrderHold(steps, qs.T)
    follower = TaskPathFollower(task, Q_HOME, 0.0, task.t_drop, 1e-3, ik, WIDE)
    follower.value(0.1)
    assert follower.solved == 102  # the steps to the end of 0.1 s's segment only
    for t in np.random.default_rng(0).uniform(0.0, task.t_drop, 300):
        np.testing.assert_array_equal(follower.value(t), reference.value(t))
        np.testing.assert_array_equal(follower.EvalDerivative(t, 1), reference.EvalDerivative(t, 1))
    follower.solve_through(len(follower.times) - 1)
    np.testing.assert_array_equal(follower.q, qs)
    np.testing.assert_array_equal(follower.value(task.t_drop + 1.0).ravel(), qs[-1])
    np.testing.assert_array_equal(follower.EvalDerivative(task.t_drop, 2), np.zeros((6, 1)))
    whole = track_task_path(task, Q_HOME, 0.0, task.t_drop, 1e-3, ik, WIDE)
    assert whole.success
    np.testing.assert_array_equal(whole.q, qs)  # the whole-path solve: the same steps
    np.testing.assert_array_equal(whole.iterations, follower.iterations)


def test_a_task_space_replan_is_one_ik_check_and_the_path_the_whole_solve_gives(monkeypatch):
    """planning.replan_task_space: the catch moved by 36 mm at t = 0.3 s. The re-plan makes one
    IK solve (the catch pose's check), where plan_catch solves the whole remaining path; its
    follower then gives plan_catch's path from the same start to the bit, which puts the palm
    on the new catch pose at the catch time."""
    from catchbot.planning import TaskPathFollower, poses, replan_task_space, search, task_path

    c, _ = _thesis_task_path()
    ik = IkConfig(method="robust")
    first = plan_catch(Q_HOME, 0.0, PredictedCatch.from_crossing(c), THESIS_RULE, ik, 1e-3, WIDE)
    assert first.success and first.joint_cubic is None
    t, t_new = 0.3, c.time + 0.01
    q_now = first.trajectory().value(t).ravel()
    p_new = c.p_WBall + np.array([0.03, 0.0, -0.02])
    solves = []
    real_solve = search.solve_ik
    for module in (search, task_path, poses):  # every planning module that solves IK
        monkeypatch.setattr(
            module, "solve_ik", lambda *a, **k: solves.append(1) or real_solve(*a, **k)
        )
    new = replan_task_space(
        first, q_now, t, PredictedCatch(t_new, p_new, c.v_WBall), THESIS_RULE, ik, 1e-3, WIDE
    )
    assert len(solves) == 1 and new.reaches_catch and new.orientation_shortfall == 0.0
    assert isinstance(new.joints, TaskPathFollower) and new.joints.solved == 0
    del solves[:]
    whole = plan_catch(
        q_now,
        t,
        PredictedCatch(t_new, p_new, c.v_WBall),
        THESIS_RULE,
        ik,
        1e-3,
        WIDE,
        *first.continuation(t),
    )
    assert len(solves) > 1000  # negative control: the whole path, one solve a step
    monkeypatch.undo()
    new.joints.solve_through(len(new.joints.times) - 1)
    assert new.success and whole.success
    np.testing.assert_array_equal(new.joints.q, whole.joints.q)
    q_catch = new.trajectory().value(t_new).ravel()
    assert max(pose_error(forward_kinematics(q_catch), catch_pose(p_new, c.v_WBall))) <= 2.5e-4
    # Not the first plan's catch: the palm moved with the ball.
    assert pose_error(forward_kinematics(q_catch), first.task.X_TP_catch)[0] > 0.03


def test_the_follower_holds_its_last_solution_where_the_ik_fails():
    """A task path to a catch pose 0.6 m beyond the reach: the follower stops at the step where
    the IK first fails (track_task_path's), holds the last solution from there on with zero
    velocity, and says where and why."""
    from catchbot.kinematics import IkStatus
    from catchbot.planning import TaskPathFollower, track_task_path

    c, task = _thesis_task_path(p_offset=(0.6, 0.0, 0.0))
    ik = IkConfig(method="robust")
    whole = track_task_path(task, Q_HOME, 0.0, task.t_drop, 1e-3, ik, WIDE)
    follower = TaskPathFollower(task, Q_HOME, 0.0, task.t_drop, 1e-3, ik, WIDE)
    assert follower.success  # nothing solved yet
    q_late = follower.value(c.time).ravel()
    assert not follower.success and follower.status is not IkStatus.CONVERGED
    assert follower.status is whole.status and 0.0 < follower.failed_at == whole.failed_at < c.time
    np.testing.assert_array_equal(follower.q, whole.q)
    np.testing.assert_array_equal(q_late, whole.q[-1])
    np.testing.assert_array_equal(follower.EvalDerivative(c.time, 1), np.zeros((6, 1)))


def test_a_point_the_quick_fit_cannot_reach_is_out_of_reach_without_the_search(monkeypatch):
    """PlanConfig.position_check. At a point of the catch plane inside MAX_REACH_M that the
    arm cannot reach (docs/region's throw 58 crosses the plane there, unreachable in that map)
    the plan is out of reach without the fits (nearest_facing_configuration runs only for the
    quick check, with its 40 evaluations), as the whole search (position_check false) finds.
    Where the rule's pose is out of reach but the point is not (the thesis grid's centre,
    within the human ranges) the check passes and the plan is the search's, to the bit."""
    import dataclasses

    from catchbot.kinematics import MAX_REACH_M
    from catchbot.planning import poses, search

    config = PlanConfig()
    quick = dataclasses.replace(config, position_check=True)
    full = dataclasses.replace(config, position_check=False)
    calls = []
    fit = poses.nearest_facing_configuration

    def counted(*args, **kwargs):
        calls.append(kwargs.get("max_nfev", 300))
        return fit(*args, **kwargs)

    for module in (search, poses):  # its callers: the free-roll fit and the quick check
        monkeypatch.setattr(module, "nearest_facing_configuration", counted)
    p = np.array([0.7326, 0.35, 0.2226])
    assert np.linalg.norm(p) < MAX_REACH_M
    v = np.array([-0.5, -6.3, -2.0])
    plans = {}
    for name, c in (("quick", quick), ("full", full)):
        calls.clear()
        plans[name] = plan_catch(
            Q_HOME, 0.1, PredictedCatch(0.55, p, v), c, limits=HUMAN_JOINT_LIMITS
        )
        assert not plans[name].reaches_catch
        assert calls == ([poses.PATH_CHECK_EVALUATIONS] if name == "quick" else [300])
    assert math.isnan(plans["quick"].roll_deg) and math.isnan(plans["full"].roll_deg)

    crossing = plane_crossing(*thesis_throw(0.2, 0.14))
    reached = [
        plan_catch(
            Q_HOME,
            0.1,
            PredictedCatch.from_crossing(crossing),
            c,
            limits=HUMAN_JOINT_LIMITS,
        )
        for c in (quick, full)
    ]
    for plan in reached:
        assert plan.reaches_catch
    q = [plan.trajectory() for plan in reached]
    times = np.linspace(q[0].start_time(), q[0].end_time(), 50)
    assert np.array_equal(q[0].vector_values(times), q[1].vector_values(times))
    assert reached[0].roll_deg == reached[1].roll_deg


def test_the_free_roll_fit_stops_at_the_first_seed_that_faces_the_ball(monkeypatch):
    """PlanConfig.facing_enough_deg. On the grid's (0.4, 0.21) throw no roll's pose is reachable
    and clear, and the free-roll fit's first seeds already face the ball: with the early stop
    (1 deg) it runs fewer fits than from every seed (0: the negative control, the best fit), and
    the palm still faces the ball within 1 deg; the full search faces it no better than 1 deg."""
    import dataclasses

    from catchbot.clearance import shared_arm_clearance
    from catchbot.planning import poses

    fits = []
    solve = poses.least_squares

    def counted(*args, **kwargs):
        fits.append(kwargs.get("max_nfev"))
        return solve(*args, **kwargs)

    monkeypatch.setattr(poses, "least_squares", counted)
    catch = PredictedCatch.from_crossing(plane_crossing(*thesis_throw(0.4, 0.21)))
    out = {}
    for enough in (1.0, 0.0):
        fits.clear()
        plan = plan_catch(
            Q_HOME,
            0.0,
            catch,
            dataclasses.replace(PlanConfig(), facing_enough_deg=enough),
            limits=HUMAN_JOINT_LIMITS,
            clearance=shared_arm_clearance().path_clearance,
        )
        assert plan.reaches_catch
        out[enough] = (fits.count(300), math.degrees(plan.orientation_shortfall))  # full fits
    assert out[1.0][0] >= 1  # the free roll's fit ran
    assert out[1.0][0] < out[0.0][0]
    assert out[1.0][1] <= 1.0 and out[0.0][1] <= 1.0
