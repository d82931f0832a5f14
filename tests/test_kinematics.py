"""The thesis's kinematics (DH table, Euler angles, IK) against independent truths."""

import math

import numpy as np
import pytest

from catchbot.kinematics import (
    ARM_JOINT_LIMITS,
    HUMAN_RANGES_DEG,
    Q_HOME,
    R_W_T,
    WIDE_JOINT_LIMITS,
    IkConfig,
    IkStatus,
    anatomical_angles,
    dh_frames,
    euler_from_rotation,
    forward_kinematics,
    geometric_jacobian,
    pose_error,
    pose_to_task,
    rotation_from_euler,
    solve_ik,
    thesis_residual,
    to_world,
)


def random_q(rng, n, limits=WIDE_JOINT_LIMITS):
    """Configurations over the wide ranges (the thesis's IK is tested where the thesis used it)."""
    lo, hi = np.array(limits.lower), np.array(limits.upper)
    return lo + (hi - lo) * rng.random((n, 6))


def test_fast_fk_is_the_dh_product():
    rng = np.random.default_rng(0)
    for q in random_q(rng, 200):
        np.testing.assert_allclose(forward_kinematics(q), dh_frames(q)[-1], atol=1e-14)


def test_home_pose_is_the_thesis_one():
    X = forward_kinematics(Q_HOME)
    # Section 5.2.1 / thesis_data.yaml: palm at T (0.1674, -0.333, -0.3535), normal +y_T.
    np.testing.assert_allclose(X[:3, 3], [0.1674, -0.333, -0.3535], atol=5e-4)
    np.testing.assert_allclose(X[:3, 2], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(X[:3, 1], [-1, 0, 0], atol=1e-12)  # side vector, App. A
    X_W = to_world(X)
    np.testing.assert_allclose(X_W[:3, 3], [0.1674, 0.3535, -0.333], atol=5e-4)
    np.testing.assert_allclose(X_W[:3, 2], [0, 0, 1], atol=1e-12)  # facing up in W
    assert np.allclose(R_W_T @ [0, 1, 0], [0, 0, 1])


def test_euler_angles_round_trip_and_match_appendix_a_formulas():
    rng = np.random.default_rng(1)
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        w, x, y, z = q
        R = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        theta, phi, gamma = euler_from_rotation(R)
        assert theta == pytest.approx(math.acos(R[2, 2]))
        assert phi == pytest.approx(math.atan2(R[2, 0], R[2, 1]))
        assert gamma == pytest.approx(math.atan2(R[0, 2], R[1, 2]))
        if abs(R[2, 2]) < 0.999:  # away from the ZXZ singularity
            np.testing.assert_allclose(rotation_from_euler([theta, phi, gamma]), R, atol=1e-9)


def test_geometric_jacobian_is_the_derivative_of_the_dh_kinematics():
    rng = np.random.default_rng(2)
    h = 1e-6
    worst = 0.0
    for q in random_q(rng, 50):
        J = geometric_jacobian(q)
        X = forward_kinematics(q)
        for k in range(6):
            dq = np.zeros(6)
            dq[k] = h
            Xp, Xm = forward_kinematics(q + dq), forward_kinematics(q - dq)
            v = (Xp[:3, 3] - Xm[:3, 3]) / (2 * h)
            W = (Xp[:3, :3] - Xm[:3, :3]) / (2 * h) @ X[:3, :3].T  # skew(w)
            w = np.array([W[2, 1], W[0, 2], W[1, 0]])
            worst = max(worst, np.abs(J[3:, k] - v).max(), np.abs(J[:3, k] - w).max())
    assert worst < 1e-8


@pytest.mark.parametrize("method", ["robust", "thesis"])
def test_ik_round_trip_from_a_nearby_seed(method):
    rng = np.random.default_rng(3)
    config = IkConfig(method=method)
    tested = 0
    for q in random_q(rng, 100):
        q_target = q + rng.normal(scale=0.05, size=6)
        X = forward_kinematics(q_target)
        if not WIDE_JOINT_LIMITS.contains(q_target, margin=-0.05):
            continue  # a target at a limit is the joint-limit test's business
        if np.linalg.svd(geometric_jacobian(q_target))[1][-1] < 0.02:
            continue  # near a kinematic singularity the step is no test of the method
        if method == "thesis" and abs(X[2, 2]) > 0.98:
            continue  # the thesis's ZXZ residual is singular where the palm normal is along z_T
        tested += 1
        result = solve_ik(X, q, config, WIDE_JOINT_LIMITS)
        assert result.success, (method, result.status, result.iterations)
        dp, dr = pose_error(forward_kinematics(result.q), X)
        if method == "robust":  # its test: position (m) and geodesic angle (rad)
            assert dp <= 2.5e-4 and dr <= 2.5e-4
        else:  # the thesis's test: every task component, Euler angles one by one
            assert np.abs(thesis_residual(result.q, pose_to_task(X))).max() <= 2.5e-4
            assert dp <= 2.5e-4 * math.sqrt(3)
    assert tested > 50


def test_robust_ik_reports_an_unreachable_target_and_stays_in_the_limits():
    X = forward_kinematics(Q_HOME)
    X[:3, 3] = [1.5, 0.0, 0.0]  # 1.5 m from the shoulder; the arm reaches about 0.6 m
    result = solve_ik(X, Q_HOME)
    assert result.status is IkStatus.UNREACHABLE
    assert ARM_JOINT_LIMITS.contains(result.q)
    assert np.all(np.isfinite(result.q))
    assert result.position_error > 0.5


def test_robust_ik_reports_a_target_behind_a_joint_limit():
    q = np.array(Q_HOME)
    q[5] = ARM_JOINT_LIMITS.upper[5] + 0.3  # reachable only past the wrist's limit
    X = forward_kinematics(q)
    result = solve_ik(X, Q_HOME)
    assert result.status is IkStatus.JOINT_LIMITS
    assert ARM_JOINT_LIMITS.contains(result.q)


def test_thesis_ik_stops_with_a_status_instead_of_running_away():
    X = forward_kinematics(Q_HOME)
    X[:3, 3] = [1.5, 0.0, 0.0]
    result = solve_ik(X, Q_HOME, IkConfig(method="thesis"))
    assert not result.success
    assert result.status in (IkStatus.DIVERGED, IkStatus.MAX_ITERATIONS)
    assert np.all(np.isfinite(result.q))


def test_ik_config_rejects_bad_values():
    with pytest.raises(ValueError, match="ik method"):
        IkConfig(method="magic").validate()
    with pytest.raises(ValueError, match="tolerance"):
        IkConfig(tolerance=0.0).validate()


def test_the_human_joint_ranges_are_the_clinical_angles_they_claim():
    """The joint limits (HUMAN_RANGES_DEG mapped to q4, q5, q6) measured on the arm's geometry
    (anatomical_angles, from the DH frames): at home, the elbow at 90 deg, the palm up (90 deg
    of supination), the wrist straight; at each limit, the clinical number."""
    home = anatomical_angles(Q_HOME)
    assert home == pytest.approx(
        {"elbow_flexion": 90.0, "forearm_supination": 90.0, "wrist_extension": 0.0}, abs=1e-9
    )
    lower, upper = ARM_JOINT_LIMITS.lower, ARM_JOINT_LIMITS.upper
    for joint, name, at_lower, at_upper in (
        (3, "elbow_flexion", 0, 1),
        (4, "forearm_supination", 0, 1),
        (5, "wrist_extension", 1, 0),
    ):  # q6 grows as the wrist flexes
        for bound, index in ((lower, at_lower), (upper, at_upper)):
            q = np.array(Q_HOME)
            q[joint] = bound[joint]
            expected = HUMAN_RANGES_DEG[name][index]
            assert anatomical_angles(q)[name] == pytest.approx(expected, abs=1e-6), (name, bound)
    # The first sessions' ranges let the wrist extend 164 deg: no human wrist does (70).
    q = np.array(Q_HOME)
    q[5] = WIDE_JOINT_LIMITS.lower[5]
    assert anatomical_angles(q)["wrist_extension"] > 150.0


def test_the_elbow_and_forearm_angles_hold_across_a_straight_elbow():
    """anatomical_angles measures on the elbow's axis: where the elbow is bent it must equal the
    measure on the upper arm and forearm alone (the angle between them, the plane they span),
    on random poses; past straight the flexion must turn negative and the supination keep its
    value, where the plane the two span flips (the negative control: its supination turns by
    180 deg)."""
    rng = np.random.default_rng(5)
    lower, upper = np.asarray(ARM_JOINT_LIMITS.lower), np.asarray(ARM_JOINT_LIMITS.upper)

    def on_the_links(q):
        frames = dh_frames(q)
        p = [f[:3, 3] for f in frames]
        u, f = p[5] - p[4], p[9] - p[8]
        f_axis = f / np.linalg.norm(f)
        flexion = math.acos(float(u @ f) / np.linalg.norm(u) / np.linalg.norm(f))
        midline = -np.cross(u, f) / np.linalg.norm(np.cross(u, f))
        z_P = frames[10][:3, 2]
        normal = z_P - f_axis * float(f_axis @ z_P)
        supination = math.atan2(float(np.cross(midline, normal) @ f_axis), float(midline @ normal))
        return math.degrees(flexion), math.degrees(supination)

    for _ in range(200):
        q = rng.uniform(lower, upper)
        q[3] = max(q[3], lower[3] + math.radians(1.0))
        a = anatomical_angles(q)
        flexion, supination = on_the_links(q)
        assert a["elbow_flexion"] == pytest.approx(flexion, abs=1e-9)
        assert a["forearm_supination"] == pytest.approx(supination, abs=1e-9)
        bent = a["forearm_supination"]
        q[3] = lower[3] - math.radians(3.0)  # 3 deg past straight
        past = anatomical_angles(q)
        assert past["elbow_flexion"] == pytest.approx(-3.0, abs=1e-9)
        assert past["forearm_supination"] == pytest.approx(bent, abs=1e-9)
        turn = (on_the_links(q)[1] - bent) % 360.0
        assert turn == pytest.approx(180.0, abs=1e-6)


def test_no_palm_position_is_beyond_max_reach():
    """MAX_REACH_M (the DH offsets' sum) bounds every palm position, and is not loose by much:
    20,000 configurations over the wide ranges reach within 10 % of it."""
    from catchbot.kinematics import MAX_REACH_M

    rng = np.random.default_rng(0)
    lower, upper = np.asarray(WIDE_JOINT_LIMITS.lower), np.asarray(WIDE_JOINT_LIMITS.upper)
    reach = max(
        np.linalg.norm(forward_kinematics(lower + rng.uniform(size=6) * (upper - lower))[:3, 3])
        for _ in range(20_000)
    )
    assert 0.9 * MAX_REACH_M < reach <= MAX_REACH_M


def test_batched_forward_kinematics_is_the_single_one_row_by_row():
    from catchbot.kinematics import forward_kinematics_batch

    rng = np.random.default_rng(1)
    q = rng.uniform(-math.pi, math.pi, size=(50, 6))
    np.testing.assert_allclose(
        forward_kinematics_batch(q), np.array([forward_kinematics(qi) for qi in q]), atol=1e-14
    )
    assert forward_kinematics_batch(q[:0]).shape == (0, 4, 4)


def test_an_ik_solve_without_the_diagnosis_finds_the_same_q_and_only_names_less():
    """A pose the arm reaches only past a joint limit: the robust solve stalls against the
    limit. diagnose=True (the default) solves again without the limits and names it
    JOINT_LIMITS; diagnose=False (the planner's scans) skips that solve and says UNREACHABLE,
    with the same q and the same failure. A pose beyond the reach is UNREACHABLE either way."""
    from catchbot.kinematics import ARM_JOINT_LIMITS, IkConfig, IkStatus, solve_ik

    limits = ARM_JOINT_LIMITS
    for j in range(1, 6):
        q_past = np.array(Q_HOME, dtype=float)
        q_past[j] = limits.upper[j] + 0.4
        X = forward_kinematics(q_past)
        told = solve_ik(X, Q_HOME, IkConfig(), limits)
        quick = solve_ik(X, Q_HOME, IkConfig(), limits, diagnose=False)
        assert told.status is IkStatus.JOINT_LIMITS and quick.status is IkStatus.UNREACHABLE
        np.testing.assert_array_equal(told.q, quick.q)
        assert not told.success and not quick.success
    far = forward_kinematics(np.array(Q_HOME, dtype=float))
    far[:3, 3] = [2.0, 0.0, 0.0]
    assert solve_ik(far, Q_HOME, IkConfig(), limits).status is IkStatus.UNREACHABLE
    # Where the solve converges, it is the same solve.
    X = forward_kinematics(np.array(Q_HOME) + 0.1)
    np.testing.assert_array_equal(solve_ik(X, Q_HOME).q, solve_ik(X, Q_HOME, diagnose=False).q)


def test_the_fits_shared_frames_give_the_same_numbers_as_each_function_alone():
    """planning's fits take FK, the Jacobian and the shoulder's excess from one joint_frames(q):
    the same numbers, to the bit, as forward_kinematics, geometric_jacobian and
    shoulder_excess_deg computed alone."""
    from catchbot.kinematics import (
        geometric_jacobian,
        geometric_jacobian_of_frames,
        joint_frames,
        shoulder_excess_deg,
    )

    rng = np.random.default_rng(3)
    excesses = []
    for q in rng.uniform(-3.0, 3.0, size=(20, 6)):
        frames, X = joint_frames(q)
        np.testing.assert_array_equal(X, forward_kinematics(q))
        np.testing.assert_array_equal(
            geometric_jacobian_of_frames(frames, X), geometric_jacobian(q)
        )
        excesses.append(shoulder_excess_deg(q))
        assert shoulder_excess_deg(q, frames) == excesses[-1]
    assert max(excesses) > 1.0  # some of the poses are past the ranges (the check has teeth)
