"""The catch point chosen along the ball's predicted path (plan.catch_point: path): the path
against the ballistics and the drag flight, the candidate points, and a throw the plane's rule
cannot catch that the path's can."""

import numpy as np
import pytest

from catchbot.ballistics import ballistic_state, plane_crossing, thesis_throw
from catchbot.contact import BALL_MASS, BALL_RADIUS
from catchbot.drag import DragConfig, drag_flight
from catchbot.kinematics import MAX_REACH_M
from catchbot.planning import COMFORT_REACH_M, PATH_MIN_Y_M, PlanConfig, path_candidates
from catchbot.prediction import PredictedCatch, PredictedPath


def _catch(p0, v0, k=0.0):
    c = plane_crossing(p0, v0)
    return PredictedCatch(
        c.time, c.p_WBall, c.v_WBall, path=PredictedPath(0.0, np.concatenate([p0, v0]), k)
    )


def test_the_path_is_the_parabola_and_with_drag_the_drag_flight():
    p0, v0 = thesis_throw(0.2, 0.14)
    times = np.array([0.3, 0.1, 0.75, 0.0])  # in any order
    p, v = PredictedPath(0.0, np.concatenate([p0, v0])).states(times)
    for k, t in enumerate(times):
        expected = ballistic_state(p0, v0, t)
        np.testing.assert_allclose(p[k], expected[0], atol=1e-12)
        np.testing.assert_allclose(v[k], expected[1], atol=1e-12)
    air = DragConfig(enabled=True)
    k = air.k(BALL_MASS, BALL_RADIUS)
    p, v = PredictedPath(0.0, np.concatenate([p0, v0]), k).states(times)
    p_ref, v_ref = drag_flight(p0, v0, np.sort(times), BALL_MASS, BALL_RADIUS, air)
    order = np.argsort(times)
    np.testing.assert_allclose(p[order], p_ref, atol=1e-7)  # RK4 at 10 ms against solve_ivp
    np.testing.assert_allclose(v[order], v_ref, atol=1e-7)


def test_moving_a_catch_along_its_path_keeps_it_on_the_path():
    p0, v0 = thesis_throw(0.2, 0.14)
    moved = _catch(p0, v0).at(0.5)
    expected = ballistic_state(p0, v0, 0.5)
    assert moved.t == 0.5
    np.testing.assert_allclose(moved.p_W, expected[0], atol=1e-12)
    np.testing.assert_allclose(moved.v_W, expected[1], atol=1e-12)


def test_the_candidates_are_the_plane_point_then_points_in_reach_nearest_a_comfortable_reach():
    p0, v0 = thesis_throw(0.2, 0.14)
    catch = _catch(p0, v0)
    config = PlanConfig(catch_point="path", path_candidates=50, plane_min_lead_s=0.35)
    candidates = path_candidates(catch, 0.0, config)
    assert candidates[0] is catch
    rest = candidates[1:]
    assert len(rest) > 3
    r = np.array([np.linalg.norm(c.p_W) for c in rest])
    assert np.all(r <= MAX_REACH_M) and all(c.p_W[1] >= PATH_MIN_Y_M for c in rest)
    assert np.all(np.diff(np.abs(r - COMFORT_REACH_M)) >= 0.0)  # nearest the comfort first
    assert all(c.t >= config.path_min_lead_s for c in rest)
    # Less than plane_min_lead_s ahead, the plane's point is not a candidate.
    late = path_candidates(catch, catch.t - 0.1, config)
    assert catch not in late and all(c.t >= catch.t - 0.1 + config.path_min_lead_s for c in late)
    # By default (plane_min_lead_s 0) the plane's point comes first while it is ahead at all,
    # the path's points after it as before.
    default = PlanConfig(catch_point="path", path_candidates=50)
    eager = path_candidates(catch, catch.t - 0.1, default)
    assert eager[0] is catch and eager[1:] == late[: len(eager) - 1]
    assert catch not in path_candidates(catch, catch.t + 0.01, default)
    assert len(path_candidates(catch, 0.0, PlanConfig(path_candidates=2))) == 2


@pytest.mark.parametrize("catch_point, waist_deg", [("plane", 0.0), ("path", 0.0), ("plane", 40.0)])
def test_a_throw_past_the_planes_reach_is_caught_on_its_path(catch_point, waist_deg):
    """The third throw of the region map (seed 0) crosses the plane at (0.70, 0.35, -0.17) m,
    1 m from the shoulder: unreachable for the plane's rule with the body welded; on its path
    the arm catches it nearer the body (negative control: the plane's rule). With the waist
    the plane's rule reaches it too, the trunk turned (catchbot.planning.waist)."""
    from catchbot.experiment import run_catch
    from catchbot.region import region_throws
    from catchbot.scenario import load_scenario

    throw = region_throws(3, seed=0)[2].throw
    scenario = load_scenario(
        overrides=f"{{plan: {{catch_point: {catch_point}}}, waist: {{limit_deg: {waist_deg}}}}}"
    )
    r = run_catch(scenario, throw).result
    if catch_point == "plane" and not waist_deg:
        assert r.verdict == "unreachable"
    elif catch_point == "plane":
        assert r.verdict == "caught" and r.waist_yaw_deg != 0.0
        assert abs(r.catch_point_m[1] - 0.35) < 1e-6  # on the plane
    else:
        # The hand first (the cupped hand's digits may meet the ball before the palm), not
        # the arm's links.
        assert r.verdict == "caught" and r.first_touch not in (None, "arm", "other")
        assert r.catch_point_m[1] < 0.35 - 0.05  # not on the plane
        assert np.linalg.norm(r.catch_point_m) <= MAX_REACH_M


def test_on_the_grid_the_path_rule_catches_where_the_plane_rule_does():
    """Where the plane's point is a clear, reachable catch, the path's rule takes it."""
    from catchbot.kinematics import Q_HOME
    from catchbot.planning import plan_along_path

    p0, v0 = thesis_throw(0.2, 0.14)
    catch = _catch(p0, v0)
    plan, chosen = plan_along_path(Q_HOME, 0.0, catch, PlanConfig(catch_point="path"))
    assert chosen is catch and plan.success


def test_with_a_camera_a_catch_on_the_plane_is_the_planes_rules(camera_catch):
    """The path's rule takes the plane's point when the arm can catch there, and its re-plans
    then follow the plane's crossing as the plane's rule does: the same run, field for field
    (a catch held at its first time would drift off the plane by v_y times the time's change,
    and six borderline throws of the map were dropped that way)."""
    from catchbot.experiment import Throw, run_catch
    from catchbot.scenario import load_scenario

    scenario = load_scenario("Camera", overrides="{plan: {catch_point: path}}")
    along = run_catch(scenario, Throw.at_target(0.2, 0.14)).result.to_dict()
    plane = camera_catch.result.to_dict()
    for r in (along, plane):
        r.pop("wall_time_s")
    assert along == plane and along["replans"] > 0
