"""The IK trajectory source: plans the catch and the drop, and outputs the desired arm state."""

import dataclasses
import math
from collections.abc import Callable

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from catchbot.ballistics import FLOOR_Z
from catchbot.contract import (
    NO_CATCH,
    NO_PLAN,
    CatchPhases,
    NoCatch,
    PlanRecord,
    PredictedCatch,
    declare_typed_input,
    declare_typed_output,
)
from catchbot.kinematics import ARM_JOINT_LIMITS, NUM_JOINTS, IkConfig, JointLimits
from catchbot.planning import (
    CatchPlan,
    PlanConfig,
    plan_along_path,
    plan_catch,
    replan_joint_space,
    replan_task_space,
)
from catchbot.planning.waist import WaistDrive
from catchbot.throwing.plan import ThrowPlanner, join

#: After a plan that found no path, a re-measured catch is tried again only once it has moved
#: by more than this many re-plan tolerances from the failed one.
RETRY_AFTER_FAILURE = 4.0


#: Refuse a re-plan whose motion to its catch needs more torque than a limit (where the scenario
#: applies them); a test turns it off to show the spike it prevents.
REFUSE_REPLANS_OVER_TORQUE_LIMITS = True
#: Refuse a re-plan whose reach runs into the body (a scenario with a body), where the plan it
#: would replace keeps clear of it; a test turns it off.
REFUSE_REPLANS_INTO_THE_BODY = True


def refuse_replan(current: CatchPlan, new: CatchPlan, config: PlanConfig) -> bool:
    """Whether a re-plan is refused, the arm going on with the plan it has: too late to move the
    catch that far, its motion needs more than a motor's limit (one 3 ms before the catch asked
    8 x the shoulder's: docs/region.md); or it runs into the body where `current` keeps clear of
    it (docs/body.md). nan (not measured) is neither over nor into."""
    if REFUSE_REPLANS_OVER_TORQUE_LIMITS and new.torque_ratio > 1.0:
        return True
    limit = config.min_body_clearance_m
    return bool(
        REFUSE_REPLANS_INTO_THE_BODY
        and new.body_clearance_m < limit
        and not current.body_clearance_m < limit
    )


class CatchTrajectorySource(LeafSystem):
    """Plans the catch and the drop (catchbot.planning.plan_catch) and outputs the desired
    joint positions and velocities of the six arm joints along the plan: cubics in the joint
    angles, or the thesis's task-space cubics (section 5.2.3) through the IK, one solve per
    control step. The one owner of the plan being followed.

    Input ``catch`` (abstract): the predictor's PredictedCatch, or NoCatch. Outputs
    ``desired_state``: [q_d (6) rad, v_d (6) rad/s], v_d the derivative of the plan's q_d(t),
    as Appendix A feeds its PD law; and ``plan`` (abstract): the PlanRecord of the plan the
    arm follows (its catch, and the catch's phases from ``phases(t_catch)``, the scenario's
    one owner of them: Scenario.phases), NO_PLAN while there is none, for the grasp. Until a
    catch arrives, and when the plan fails (no IK solution along the path: the catch is out of
    reach), the arm holds q_start.

    The plan is made in a periodic update every ``period`` seconds, but only when the catch
    input changed: once, for the thesis's single measurement; again whenever a re-measured
    catch moves by more than replan_tolerance_m, starting from where the current plan is. With
    plan.catch_point "path" the first plan may choose another point of the predicted path
    (planning.plan_along_path), and a re-plan keeps its time on the newly predicted path. A
    re-plan that finds no path leaves the current plan in place; after a first plan that
    found none, a catch is tried again once it has moved by RETRY_AFTER_FAILURE tolerances.

    With a throw_planner (catchbot.throwing.plan.ThrowPlanner) each plan that reaches the catch
    goes on, from the end of its hold, into the throw's wind-up, swing and follow-through to the
    target in the numeric parameter ``p_WTarget`` (m, W; set_target), instead of the drop; the
    record's ``throw`` is the ThrowPlan. A throw that cannot be planned leaves the drop.

    With a waist (``waist``, a catchbot.planning.waist.WaistDrive) a first plan that faces the
    ball badly is tried again with the trunk turned (_first_plan), and the plan is made in the
    turned trunk's frame, its re-plans too. Output ``waist_desired_state``: the waist's PD
    command along the record's yaw (WaistDrive.desired_state), [0, 0] without a turn."""

    def __init__(
        self,
        q_start,
        phases: Callable[[float], CatchPhases],
        plan_config: PlanConfig = PlanConfig(),
        ik_config: IkConfig = IkConfig(),
        period: float = 1e-3,
        limits: JointLimits = ARM_JOINT_LIMITS,
        clearance=None,
        replan_tolerance_m: float = 0.0,
        floor_z: float = FLOOR_Z,
        torque_limits=None,
        throw_planner: ThrowPlanner | None = None,
        body=None,
        waist: WaistDrive | None = None,
    ):
        super().__init__()
        self._waist = waist
        self._throw = throw_planner
        self._target = self.DeclareNumericParameter(BasicVector(np.zeros(3)))
        self._q_start = np.asarray(q_start, dtype=float)
        self._held = np.concatenate([self._q_start, np.zeros(NUM_JOINTS)])  # (q_start at rest)
        self._plan_config, self._ik, self._period, self._limits = (
            plan_config,
            ik_config,
            period,
            limits,
        )
        self._phases = phases  # phases(t_catch) -> CatchPhases: a scenario's (Scenario.phases)
        # clearance(q_of_t, t_catch, p_WCatch, v_WCatch) -> m, for the planner's choice of the
        # palm's roll (catchbot.clearance.ArmClearance.path_clearance), or None.
        self.clearance = clearance
        # The body the arm belongs to, for the plans to keep clear of (an ArmClearance with a
        # body: catchbot.planning.plan_catch), or None.
        self.body = body
        # m: a moved catch is re-planned for only when its point moved by more than this (0:
        # any change); a joint-space re-plan is one IK fit (replan_joint_space), not the search.
        self._replan_tolerance = replan_tolerance_m
        self._floor_z = floor_z  # m: no catch on the path below it (plan.catch_point "path")
        # N m (JOINT_NAMES order): plans whose motion needs more rank last (None: no check).
        self._torque_limits = torque_limits
        self._catch = declare_typed_input(self, "catch", NO_CATCH, PredictedCatch, NoCatch)
        self._record = self.DeclareAbstractState(AbstractValue.Make(NO_PLAN))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._maybe_replan)
        self.DeclareVectorOutputPort(
            "desired_state",
            2 * NUM_JOINTS,
            self._calc_desired,
            prerequisites_of_calc={self.time_ticket(), self.abstract_state_ticket(self._record)},
        )
        if waist is not None:
            self.DeclareVectorOutputPort(
                "waist_desired_state",
                2,
                self._calc_waist,
                prerequisites_of_calc={
                    self.time_ticket(),
                    self.abstract_state_ticket(self._record),
                },
            )
        declare_typed_output(
            self,
            "plan",
            NO_PLAN,
            self._calc_plan,
            prerequisites_of_calc={self.abstract_state_ticket(self._record)},
        )

    def set_target(self, context, p_WTarget) -> None:
        """The throw's target (m, W) in this system's context."""
        context.get_mutable_numeric_parameter(self._target).SetFromVector(
            np.asarray(p_WTarget, dtype=float)
        )

    def _with_throw(self, context, plan_record: PlanRecord) -> PlanRecord:
        """The record with the throw joined to its path at the end of the hold."""
        phases = plan_record.phases
        if plan_record.plan.joint_cubic is None:
            return plan_record  # (a task-space plan: the thesis's; the throw needs joint cubics)
        q_hold = plan_record.trajectory.value(phases.hold_end).ravel()
        target = context.get_numeric_parameter(self._target).get_value()
        throw = self._throw.plan(q_hold, phases.throw, target)
        if not throw.ok:
            return dataclasses.replace(plan_record, throw=throw)
        return dataclasses.replace(
            plan_record, trajectory=join(plan_record.trajectory, throw.swing), throw=throw
        )

    def record(self, context) -> PlanRecord:
        return context.get_abstract_state(self._record).get_value()

    def _maybe_replan(self, context, state):
        catch = self._catch.Eval(context)
        record = self.record(context)
        if isinstance(catch, NoCatch) or catch is record.seen or catch == record.seen:
            return EventStatus.DidNothing()
        t = context.get_time()
        if catch.t <= t + self._period:
            return EventStatus.DidNothing()  # too late to move the catch
        seen, config = catch, self._plan_config
        along_path = config.catch_point == "path" and catch.path is not None
        if along_path and record.following and not record.on_plane:
            # The arm goes on to catch at the time it chose, wherever the new path is then (a
            # catch on the plane follows the plane's crossing, as the plane's rule does: held at
            # its first time, the point drifts off the plane by v_y times the time's change).
            # The alternatives tried and rejected: docs/HISTORY.md, "Re-plans".
            if record.catch.t <= t + self._period:
                return EventStatus.DidNothing()
            catch = catch.at(record.catch.t)
        q0, start_velocity, drop = self._q_start, None, None
        on_plane = record.on_plane if record.following else True
        if (
            record.plan is not None
            and not record.following
            and self._replan_tolerance > 0.0
            and catch.moved_from(record.catch) <= RETRY_AFTER_FAILURE * self._replan_tolerance
        ):
            # The last catch was out of reach; one so near it is too (a failing search costs
            # seconds, and would be retried at every prediction).
            return EventStatus.DidNothing()
        if record.following:
            if (
                self._replan_tolerance > 0.0
                and catch.moved_from(record.catch) <= self._replan_tolerance
            ):
                return EventStatus.DidNothing()
            # Re-plan from where the current plan is, moving as it moves, to the same drop.
            q0 = record.trajectory.value(t).ravel()
            start_velocity, drop = record.plan.continuation(t)
        if record.following:
            # A joint-space plan moves its catch configuration by one fit; a task-space one
            # makes one cubic and one IK check, its follower solving the path step by step
            # (solving the whole path again at each re-plan was most of a camera catch's time).
            turned = catch.turned(record.waist_yaw, self._waist.axis_x) if self._waist else catch
            args = (record.plan, q0, t, turned, config, self._ik, self._period, self._limits)
            if record.plan.joint_cubic is not None:
                plan = replan_joint_space(*args, torque_limits=self._torque_limits, body=self.body)
            else:
                plan = replan_task_space(*args)
        else:
            plan, catch, turn = self._first_plan(q0, t, catch, along_path)
            on_plane = catch is seen
        refused = record.following and refuse_replan(record.plan, plan, self._plan_config)
        if plan.reaches_catch and not refused:
            # (A path that fails on the way to the drop is followed to its last solution.)
            new = PlanRecord(
                seen,
                catch,
                plan,
                t,
                plan.trajectory(),
                record.replans + record.following,
                self._phases(catch.t),
                on_plane,
            )
            if self._throw is not None:
                new = self._with_throw(context, new)
            turn = record.waist_turn if record.following else turn
            if turn is not None:
                phases = new.phases
                new = dataclasses.replace(
                    new, waist_turn=turn, waist=turn.motion(phases.hold_end, phases.at_drop)
                )
        elif record.following:
            new = dataclasses.replace(record, seen=seen)  # keep following the old plan
        else:
            new = PlanRecord(seen, catch, plan, t)  # nothing to follow: hold (not on the port)
        state.get_mutable_abstract_state(self._record).set_value(new)
        return EventStatus.Succeeded()

    def _plan_once(self, q0, t, catch, along_path):
        """(plan, the catch it goes to): the search at the catch point or along its path."""
        args = (q0, t, catch, self._plan_config, self._ik, self._period, self._limits)
        if along_path:
            return plan_along_path(
                *args,
                self.clearance,
                self._floor_z,
                self._torque_limits,
                body=self.body,
            )
        plan = plan_catch(*args, None, None, self.clearance, self._torque_limits, body=self.body)
        return plan, catch

    def _first_plan(self, q0, t, catch, along_path):
        """(plan, its catch in W, the WaistTurn or None): the first plan of a catch; with a
        waist, where the plan faces the ball worse than its min_shortfall_deg, the plans with
        the body turned by each of its turns too, the one that faces it best kept where it is
        at least min_gain_deg better (catchbot.planning.waist)."""
        plan, chosen = self._plan_once(q0, t, catch, along_path)
        waist = self._waist
        if waist is None:
            return plan, chosen, None
        cfg = waist.config
        if plan.reaches_catch and plan.orientation_shortfall <= math.radians(cfg.min_shortfall_deg):
            return plan, chosen, None
        best = (plan, chosen, None)
        for yaw in cfg.turns_rad():
            if not along_path and waist.turn(t, yaw, catch.t) is None:
                continue  # too late to turn that far
            seen = catch.turned(yaw, waist.axis_x)
            p, at = self._plan_once(q0, t, seen, along_path)
            turn = waist.turn(t, yaw, at.t)
            if not p.reaches_catch or turn is None:
                continue
            # Against the plan without a turn, a turn must win by min_gain_deg.
            unturned = best[2] is None and best[0].reaches_catch
            margin = math.radians(cfg.min_gain_deg) if unturned else 0.0
            if p.orientation_shortfall < best[0].orientation_shortfall - margin:
                best = (p, catch if at is seen else catch.at(at.t), turn)
        return best

    def _calc_waist(self, context, output):
        record = self.record(context)
        if not record.following or record.waist is None:
            output.SetFromVector(np.zeros(2))
            return
        output.SetFromVector(self._waist.desired_state(record.waist, context.get_time()))

    def _calc_plan(self, context, output):
        record = self.record(context)
        output.set_value(record if record.following else NO_PLAN)

    def _calc_desired(self, context, output):
        trajectory = self.record(context).trajectory
        if trajectory is None:
            output.SetFromVector(self._held)
            return
        t = min(max(context.get_time(), trajectory.start_time()), trajectory.end_time())
        v = (
            trajectory.EvalDerivative(t, 1).ravel()
            if t < trajectory.end_time()
            else np.zeros(NUM_JOINTS)
        )
        output.SetFromVector(np.concatenate([trajectory.value(t).ravel(), v]))
