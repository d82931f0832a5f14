"""What a catch run measured: the CatchResult (the numbers ``catchbot catch --json`` prints)
and the CatchRun (the time series behind them, for plots), from a finished simulation's logs
(:func:`measure`)."""

import dataclasses
import math

import numpy as np

from catchbot import losses, metrics
from catchbot.arm_model import actuator_limits, load_bin_geometry, waist_axis_x
from catchbot.ballistics import CATCH_PLANE_Y
from catchbot.diagram import CatchDiagram
from catchbot.kinematics import JOINT_NAMES, R_W_T, shoulder_excess_deg
from catchbot.metrics import finite_or_none
from catchbot.scenario import Scenario
from catchbot.systems import BallFilter
from catchbot.throwing.measure import throw_outcome
from catchbot.yaw import turn_points_by


@dataclasses.dataclass
class CatchResult:
    """The measurements of one catch (SI units unless the name says otherwise)."""

    verdict: str
    caught: bool
    in_bin: bool
    catch_time_s: float | None
    catch_point_m: list[float] | None
    impact_time_s: float | None
    release_time_s: float | None
    held_from_s: float | None
    held_until_s: float | None
    ball_final_position_m: list[float]
    ball_final_speed_m_s: float
    max_position_error_mm: float
    mean_position_error_mm: float
    max_position_error_before_catch_mm: float
    max_orientation_error_deg: float
    max_orientation_error_before_catch_deg: float
    mean_orientation_error_deg: float  # |Euler error| averaged over samples and the 3 angles
    mean_largest_euler_error_deg: float  # the largest of the 3 at each sample, averaged
    max_geodesic_error_deg: float
    mean_geodesic_error_deg: float
    peak_torque_nm: list[float]
    # The arm's peak |torque| (N m, joint order) in each phase of the catch: reach (from the
    # start to the hand's close command), closing (to the first contact), impact (50 ms from
    # the first contact), carry (to the release), release (to the end). Empty phases: zeros.
    peak_torque_reach_nm: list[float]
    peak_torque_closing_nm: list[float]
    peak_torque_impact_nm: list[float]
    peak_torque_carry_nm: list[float]
    peak_torque_release_nm: list[float]
    # The largest peak over the run as a fraction of each joint's limit (sdf/actuator_limits
    # .yaml); > 1 only where the limits are not applied (Scenario.apply_torque_limits false).
    peak_torque_over_limit: list[float]
    catch_orientation_shortfall_deg: float | None
    # m/s: the ball's speed relative to the palm as it first touched the hand (a cushioning
    # catch lowers it); mm: how far the ball then rebounded from the palm along its normal
    # (catchbot.metrics.impact_and_rebound). None without a touch.
    impact_speed_m_s: float | None
    rebound_mm: float | None
    # What touched the ball first (palm, a digit, arm: the arm's other links, other: the bin or
    # the floor), and when the arm's links first touched it (s): a ball that meets the forearm
    # before the palm is in the arm's way.
    first_touch: str | None
    arm_touch_s: float | None
    # When the ball first touched the body the arm belongs to (s; a ball that meets it before
    # the hand is lost to it: verdict hit_body), and when the arm's links past the upper arm or
    # the hand first touched the body (s: the arm ran into it). None: never, or no body.
    body_touch_s: float | None
    arm_body_touch_s: float | None
    # The palm's roll about its normal the planner chose (deg from the thesis's side vector) and
    # how near the ball's predicted path came to the arm's links on that plan (mm; None where it
    # was not measured: the "first" roll choice).
    catch_roll_deg: float | None
    catch_clearance_mm: float | None
    # mm: how near the planned reach came to the body (None: not measured, no body).
    plan_body_clearance_mm: float | None
    # The largest |torque| / limit the planned motion needs (inverse dynamics; None where it
    # was not checked: the limits not applied, or a task-space plan).
    plan_torque_ratio: float | None
    # deg: the most the arm's measured motion took the shoulder outside the human shoulder's
    # ranges (kinematics.shoulder_excess_deg, every SHOULDER_SAMPLE_S), 0 within them.
    shoulder_excess_deg: float
    replans: int  # plans made during the flight after the first (a camera's re-measured catch)
    # deg: the waist's turn the plan was made for (a scenario with a waist; 0: none).
    waist_yaw_deg: float
    # mm: from the catch point the arm last planned for to the ball's centre at its catch time
    # (the prediction's miss, whatever the hand then did).
    catch_prediction_error_mm: float | None
    # mm, a camera's only: how far from where the ball really crossed the catch plane the filter
    # predicted the catch point 0.5, 0.3 and 0.1 s before the hand's first touch.
    prediction_error_by_lead_mm: dict | None
    # As the ball arrived (its first touch of the hand, or the catch time without one;
    # catchbot.losses.Arrival): mm from the palm's origin to where the plan put it at the
    # catch, the palm's speed (m/s), the ball's approach off the palm's normal (deg, at a
    # touch) and the least closed digit's closure (0 open, 1 round the ball).
    palm_off_catch_mm: float | None
    palm_speed_at_arrival_m_s: float | None
    incidence_deg: float | None
    digit_closure_at_arrival: float | None
    # Why a reached throw was lost (catchbot.losses.CAUSES); None for a catch or a throw that
    # was not reached.
    loss_cause: str | None
    ik_method: str
    ik_iterations_mean: float | None
    contact_model: str
    time_step_s: float  # 0: a continuous plant, integrated to `accuracy`
    accuracy: float | None  # the continuous plant's CENIC accuracy; None for a discrete plant
    sim_time_s: float
    wall_time_s: float
    # s, when the run ended because its outcome could no longer change (the ball trapped in the
    # bin, on the floor or at rest); None when it ran to the scenario's bound instead.
    outcome_decided_s: float | None
    p_WBall0: list[float]
    v_WBall0: list[float]
    target: list[float] | None = None
    note: str | None = None
    # The throw back (Scenario.throw; catchbot.throwing.measure.ThrowOutcome says each field),
    # None without one.
    throw_error_m: float | None = None
    throw_landing_m: list[float] | None = None
    throw_target_m: list[float] | None = None
    throw_release_time_s: float | None = None
    throw_release_speed_m_s: float | None = None
    throw_planned_speed_m_s: float | None = None
    throw_direction_error_deg: float | None = None
    throw_spin_rad_s: float | None = None
    throw_release_residual: list[float] | None = None
    throw_torque_ratio_windup: float | None = None
    throw_torque_ratio_swing: float | None = None
    throw_torque_ratio_follow_through: float | None = None
    throw_note: str | None = None

    def to_dict(self) -> dict:
        """The fields as plain values, NaN and infinities as None (valid JSON)."""
        return finite_or_none(dataclasses.asdict(self))


@dataclasses.dataclass
class CatchRun:
    """A result and the time series it was measured from."""

    result: CatchResult
    t: np.ndarray  # s
    position_error: np.ndarray  # m, 3-D distance
    position_error_xyz: np.ndarray  # m (N, 3), actual - desired in W
    euler_error: np.ndarray  # rad (N, 3)
    geodesic_error: np.ndarray  # rad
    torque: np.ndarray  # N m (N, 6), arm joints in joint order
    hand_closed: np.ndarray
    p_WBall: np.ndarray  # (N, 3)
    q: np.ndarray  # rad (N, 6), the arm's joints
    q_desired: np.ndarray  # rad (N, 6), what the trajectory source asked for
    p_WPalm: np.ndarray  # m (N, 3), the palm frame's origin
    p_WPalm_desired: np.ndarray  # m (N, 3), on the planned task path
    plan: object  # the CatchPlan (None when no catch was predicted)
    # A camera's: every catch its filter predicted (PredictedCatch, oldest first), and when
    # and where the ball really crossed the catch plane ((t s, p_W m), None if it did not).
    predictions: tuple = ()
    crossing: tuple | None = None
    # (N,) the least closed digit's measured closure: 0 open (flat), 1 round the ball.
    digit_closure: np.ndarray | None = None


#: s between the samples of the measured motion the shoulder's ranges are checked at.
SHOULDER_SAMPLE_S = 0.01


def _shoulder_excess(t: np.ndarray, q: np.ndarray) -> float:

    if len(t) < 2:
        return float(max((shoulder_excess_deg(qk) for qk in q), default=0.0))
    every = max(1, int(round(SHOULDER_SAMPLE_S / (t[1] - t[0]))))  # (the logs' fixed period)
    return float(max(shoulder_excess_deg(qk) for qk in q[::every]))


#: The phases of a catch, in order, for the torques (see CatchResult).
PHASES = ("reach", "closing", "impact", "carry", "release")
IMPACT_PHASE_S = 0.05  # s after the first contact


def phase_peaks(t, torque, phases, impact_time) -> dict:
    """CatchResult's peak_torque_<phase>_nm fields from the torque series (N, 6), the catch's
    phases (scenario.phases(t_catch), or None without a catch) and the first contact's time."""
    inf = math.inf
    close = phases.close if phases is not None else inf
    release = phases.release if phases is not None else inf
    impact = impact_time if impact_time is not None else inf
    bounds = {
        "reach": (-inf, close),
        "closing": (close, impact),
        "impact": (impact, impact + IMPACT_PHASE_S),
        "carry": (impact + IMPACT_PHASE_S, release),
        "release": (release, inf),
    }
    out = {}
    for phase in PHASES:
        lo, hi = bounds[phase]
        sel = (t >= lo) & (t < hi)
        out[f"peak_torque_{phase}_nm"] = (
            np.abs(torque[sel]).max(axis=0).tolist() if sel.any() else [0.0] * torque.shape[1]
        )
    return out


def torque_limits() -> np.ndarray:
    """N m, the arm joints' torque limits (sdf/actuator_limits.yaml) in joint order."""
    limits = actuator_limits()
    return np.array([limits[j] for j in JOINT_NAMES])


def measure(
    built: CatchDiagram,
    context,
    scenario: Scenario,
    throw,
    duration: float,
    wall: float,
    outcome_decided_s: float | None = None,
) -> CatchRun:
    """The CatchRun of a finished simulation of `throw` (catchbot.experiment.Throw;
    outcome_decided_s: when an OutcomeMonitor ended it, if one did). The torques' peaks are
    read from the actuation at every integrator step where the diagram logs it (a continuous
    plant's "step_actuation"), else from the 1 ms log."""
    logs = {name: logger.FindLog(context) for name, logger in built.loggers.items()}
    t = logs["arm_state"].sample_times()
    q = logs["arm_state"].data()[built.arm_q_index].T
    record = built.trajectory_source.record(built.trajectory_source.GetMyContextFromRoot(context))
    plan = record.plan
    planned = plan is not None and plan.reaches_catch
    catch = record.catch if plan is not None else None  # PredictedCatch

    X_actual = metrics.palm_poses(q)
    thrown = record.throw is not None and record.throw.ok
    if planned and (record.replans or thrown):
        # Re-planned during the flight: the pose commanded at each time (the plan then being
        # followed), from the commanded joints.
        X_desired = metrics.palm_poses(logs["desired_state"].data()[:6].T)
    elif planned:
        # The task path; where the IK failed on the way to the drop, the arm holds the last
        # solution, and so does the desired pose.
        X_desired = plan.X_TP_at(np.minimum(t, plan.joints.times[-1]))
    else:  # the arm holds its start pose
        X_desired = np.repeat(X_actual[:1], len(t), axis=0)
    dp, de, dg = metrics.tracking_errors(X_actual, X_desired)

    names = built.actuator_joints
    arm_rows = [names.index(j) for j in JOINT_NAMES]  # the actuation logs' arm joints, in order
    torque = logs["actuation"].data()[arm_rows].T
    steps = logs.get("step_actuation", logs["actuation"])
    t_step, step_torque = steps.sample_times(), steps.data()[arm_rows].T
    ball = logs["ball_state"].data()
    p_ball = ball[4:7].T
    v_ball = ball[10:13].T
    closed = logs["hand_closed"].data()[0]
    contacts = logs["ball_contacts"].data().T
    digits = built.digits
    closure = metrics.digit_closure(
        logs["arm_state"].data()[built.digit_q_index].T,
        [d.open_rad for d in digits],
        [d.closed_rad for d in digits],
    )
    # The palm's poses are the arm's, in its base frame T: with a waist, T turns with the
    # trunk, so the ball is taken into the trunk's frame at each sample (the same floats without).
    yaw = logs["waist_state"].data()[0] if "waist_state" in logs else np.zeros(len(t))
    p_ball_trunk = turn_points_by(p_ball, -yaw, waist_axis_x()) if np.any(yaw) else p_ball
    p_ball_P = metrics.ball_in_palm_frame(p_ball_trunk, X_actual)
    hold = metrics.analyse_hold(t, p_ball_P, contacts, closure)
    impact_speed, rebound = metrics.impact_and_rebound(t, p_ball_P, hold.impact_time)
    names = built.contact_monitor.group_names
    first_touch, arm_touch = metrics.first_touches(t, contacts, names)
    body_touch = metrics.first_touch_time(t, contacts, names, "body")
    arm_body_touch = None
    if "body_contacts" in logs:  # its columns: the arm's links, the hand, "other" (not the arm)
        touching = np.flatnonzero(logs["body_contacts"].data()[:-1].max(axis=0) > 0.5)
        arm_body_touch = float(t[touching[0]]) if len(touching) else None
    prediction_error = None
    if catch is not None and t[0] <= catch.t <= t[-1]:
        p_then = np.array([np.interp(catch.t, t, p_ball[:, k]) for k in range(3)])
        prediction_error = 1e3 * float(np.linalg.norm(p_then - catch.p_W))
    by_lead, predictions = None, ()
    crossing = metrics.plane_crossing_point(t, p_ball, CATCH_PLANE_Y)
    if isinstance(built.predictor, BallFilter):
        predictions = built.predictor.record(built.predictor.GetMyContextFromRoot(context)).history
        if hold.impact_time is not None and crossing is not None:
            by_lead = metrics.prediction_errors(predictions, hold.impact_time, crossing[1])

    t_catch = float(catch.t) if catch is not None else None
    # (An unreachable catch has no release: the arm never planned for one.)
    release = scenario.phases(t_catch).release if planned else None
    bin_geometry = load_bin_geometry(scenario.bin_position)
    final_speed = float(np.linalg.norm(v_ball[-1]))
    in_bin = bin_geometry.contains(p_ball[-1], v_ball[-1])
    verdict = metrics.verdict(
        planned,
        hold,
        release if release else math.inf,
        in_bin,
        scenario.sample_period_s,
        arm_touch,
        body_touch,
    )
    catch_verdict, throw_fields = verdict, {}
    if scenario.throw.enabled:
        groups = built.contact_monitor.group_names
        hand = [k for k, name in enumerate(groups) if name not in ("arm", "body", "other")]
        outcome = throw_outcome(
            record.throw if verdict in ("not_in_bin", "caught") else None,
            record.throw.target if record.throw is not None else [math.nan] * 3,
            scenario.throw.tolerance_m,
            t,
            p_ball,
            v_ball,
            ball[7:10].T,
            contacts[:, hand].any(axis=1),
            t_step,
            step_torque,
            torque_limits(),
        )
        throw_fields = dataclasses.asdict(outcome)
        throw_verdict = throw_fields.pop("verdict")
        if verdict in ("not_in_bin", "caught"):
            # Held to the release (thrown, or dropped in the bin where no throw was planned):
            # the throw's verdict.
            verdict = throw_verdict

    before = t < (min(t_catch, hold.impact_time or math.inf) if t_catch else math.inf)
    iterations = None
    if plan is not None and plan.joint_cubic is None and len(plan.joints.iterations) > 1:
        moving = plan.joints.iterations[plan.joints.iterations > 0]
        iterations = float(moving.mean()) if len(moving) else 0.0
    note = None
    if plan is None:
        note = (
            built.predictor.error(built.predictor.GetMyContextFromRoot(context))
            or "no catch was predicted"
        )
    elif not plan.success and plan.task.path is None:  # a joint-space plan: two IK poses
        note = (
            f"the {'catch point' if not planned else 'drop pose'} is out of the arm's reach "
            f"within its joint ranges ({scenario.joint_limits})"
        )
    elif not plan.success:
        where = "to the catch" if not planned else "to the drop pose"
        note = (
            f"no IK solution along the path {where} (status {plan.joints.status.value} at "
            f"t = {plan.joints.failed_at:.3f} s)"
        )

    def deg_max(x):
        return float(np.degrees(np.max(x))) if len(x) else 0.0

    t_arrival = hold.impact_time if hold.impact_time is not None else t_catch
    catch_palm = R_W_T @ plan.X_TP(t_catch)[:3, 3] if planned and t_catch is not None else None
    at = losses.arrival(
        t,
        X_actual[:, :3, 3] @ R_W_T.T,
        catch_palm,
        p_ball_P,
        closure,
        t_arrival,
        touched=hold.impact_time is not None,
    )
    shortfall = finite_or_none(
        float(np.degrees(plan.orientation_shortfall)) if plan is not None else None
    )
    rebound_mm = 1e3 * rebound if rebound is not None else None

    result = CatchResult(
        verdict=verdict,
        caught=verdict in ("caught", "thrown", "throw_missed"),
        in_bin=in_bin,
        catch_time_s=t_catch,
        catch_point_m=catch.p_W.tolist() if t_catch is not None else None,
        impact_time_s=hold.impact_time,
        release_time_s=release,
        held_from_s=hold.first_held,
        held_until_s=hold.held_until,
        ball_final_position_m=p_ball[-1].tolist(),
        ball_final_speed_m_s=final_speed,
        max_position_error_mm=1e3 * float(dp.max()),
        mean_position_error_mm=1e3 * float(dp.mean()),
        max_position_error_before_catch_mm=1e3 * float(dp[before].max()) if before.any() else 0.0,
        max_orientation_error_deg=deg_max(np.abs(de).max(axis=1)),
        max_orientation_error_before_catch_deg=deg_max(np.abs(de[before]).max(axis=1))
        if before.any()
        else 0.0,
        # The thesis's mean (6.3, "the averages of the absolute values of the ... orientation
        # errors"): over the samples and the three Euler angles. And the mean of the error as
        # the maxima define it, the largest of the three angles at each sample.
        mean_orientation_error_deg=float(np.degrees(np.abs(de).mean())),
        mean_largest_euler_error_deg=float(np.degrees(np.abs(de).max(axis=1).mean())),
        max_geodesic_error_deg=deg_max(dg),
        mean_geodesic_error_deg=float(np.degrees(dg.mean())),
        peak_torque_nm=np.abs(step_torque).max(axis=0).tolist(),
        **phase_peaks(
            t_step,
            step_torque,
            scenario.phases(t_catch) if t_catch is not None else None,
            hold.impact_time,
        ),
        peak_torque_over_limit=(np.abs(step_torque).max(axis=0) / torque_limits()).tolist(),
        catch_orientation_shortfall_deg=shortfall,
        impact_speed_m_s=impact_speed,
        rebound_mm=rebound_mm,
        first_touch=first_touch,
        arm_touch_s=arm_touch,
        body_touch_s=body_touch,
        arm_body_touch_s=arm_body_touch,
        catch_roll_deg=plan.roll_deg if plan is not None else None,
        replans=record.replans,
        waist_yaw_deg=math.degrees(record.waist_yaw),
        catch_prediction_error_mm=prediction_error,
        prediction_error_by_lead_mm=by_lead,
        palm_off_catch_mm=at.palm_off_catch_mm,
        palm_speed_at_arrival_m_s=at.palm_speed_m_s,
        incidence_deg=at.incidence_deg,
        digit_closure_at_arrival=at.closure,
        loss_cause=losses.loss_cause(
            "caught"
            if throw_fields and catch_verdict in ("not_in_bin", "caught")
            else catch_verdict,
            first_touch,
            at,
            shortfall,
            rebound_mm,
            prediction_error,
            held_s=hold.held_until - hold.impact_time if hold.held_until is not None else None,
            arm_body_touch_s=arm_body_touch,
            t_arrival=t_arrival,
        ),
        catch_clearance_mm=finite_or_none(1e3 * plan.clearance_m) if plan is not None else None,
        plan_body_clearance_mm=(
            finite_or_none(1e3 * plan.body_clearance_m) if plan is not None else None
        ),
        plan_torque_ratio=finite_or_none(plan.torque_ratio) if plan is not None else None,
        shoulder_excess_deg=_shoulder_excess(t, q),
        ik_method=scenario.ik.method,
        ik_iterations_mean=iterations,
        contact_model=scenario.contact.model,
        time_step_s=scenario.plant.time_step,
        accuracy=scenario.simulator_config.accuracy if scenario.continuous else None,
        sim_time_s=float(duration),
        wall_time_s=float(wall),
        outcome_decided_s=outcome_decided_s,
        p_WBall0=list(map(float, throw.p_WBall)),
        v_WBall0=list(map(float, throw.v_WBall)),
        target=throw.target,
        note=note,
        **throw_fields,
    )
    p_palm = turn_points_by(X_actual[:, :3, 3] @ R_W_T.T, yaw, waist_axis_x())
    p_palm_desired = turn_points_by(X_desired[:, :3, 3] @ R_W_T.T, yaw, waist_axis_x())
    q_desired = logs["desired_state"].data()[:6].T
    return CatchRun(
        result,
        t,
        dp,
        p_palm - p_palm_desired,
        de,
        dg,
        torque,
        closed,
        p_ball,
        q,
        q_desired,
        p_palm,
        p_palm_desired,
        plan,
        predictions,
        crossing,
        closure,
    )


__all__ = ["PHASES", "CatchResult", "CatchRun", "measure", "phase_peaks", "torque_limits"]
