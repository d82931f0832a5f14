"""The arm's feedforward torque: the inverse dynamics of the motion the plan asks for."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from catchbot.contract import NO_PLAN, PlanRecord, declare_typed_input
from catchbot.dynamics import shared_arm_dynamics
from catchbot.kinematics import JOINT_NAMES
from catchbot.planning.waist import yaw_at


class ArmFeedforward(LeafSystem):
    """tau_ff = M(q_d) q_d'' + C(q_d, q_d') q_d' - tau_g(q_d): the torques the planned motion
    needs (catchbot.dynamics, gravity included), added by the plant to its PD actuators' own
    torques, so that the PD only corrects errors instead of producing the whole motion from
    them. On a discrete plant it is the actuation input (Drake adds a PD-controlled actuator's
    actuation input as a feedforward term); on a continuous one the diagram folds it into the
    desired position as q_d + tau_ff / Kp, the same torque (build_catch_diagram says why).

    Input ``plan`` (abstract): the PlanRecord the arm follows (CatchTrajectorySource's), or
    NO_PLAN: then the gravity torque of q_start. Output ``actuation``: one value per actuator of
    the arm's model instance, in `actuator_joints` order. It depends on time and the plan only
    (the desired motion, not the measured state: no feedback loop).

    The digits' entries are zero, or with ``digits`` (their proximal joints' names, in
    sdf/hand.yaml's order) the torque that holds each open digit still in the palm as the arm
    moves (ArmDynamics.torques_with_digits): the soft digits' PD (HandGains) then shapes the
    hand instead of being swung open by the reach (docs/region.md measures it). arm=False
    leaves the arm's entries zero (the digits' alone).

    With ``waist`` (the arm on a body that turns at the waist), a plan that turns the trunk
    (PlanRecord.waist) has the torques of the arm's motion on the turning trunk: the turn's
    acceleration and rate act on the arm as its base's do (ArmDynamics(waist=True)); a plan
    that does not turn it has the welded arm's, as before (docs/body.md measures the
    difference)."""

    def __init__(
        self,
        q_start,
        actuator_joints,
        digits=None,
        arm: bool = True,
        max_slant_deg=180.0,
        waist: bool = False,
    ):
        super().__init__()
        # deg: the digits are held only for a catch whose ball comes in within this of the
        # palm's normal (the plan's catch pose and velocity), else their entries are zero.
        self._max_slant = float(max_slant_deg)
        self._slant = (None, 0.0)  # (the plan record, its catch's slant, deg)
        self._q_start = np.asarray(q_start, dtype=float)
        self._index = np.array([list(actuator_joints).index(n) for n in JOINT_NAMES])
        self._arm = arm
        self._digits = (
            None if digits is None else np.array([list(actuator_joints).index(n) for n in digits])
        )
        self._n = len(actuator_joints)
        self._dynamics = shared_arm_dynamics()
        self._turning = shared_arm_dynamics(waist=True) if waist else None
        self._plan = declare_typed_input(self, "plan", NO_PLAN, PlanRecord)
        self.DeclareVectorOutputPort("actuation", self._n, self._calc)

    def _calc(self, context, output):
        record = self._plan.Eval(context)
        q, v, a = self._q_start, np.zeros(6), np.zeros(6)
        dynamics, yaw = self._dynamics, None
        if record.following and record.waist is not None and self._turning is not None:
            dynamics, yaw = self._turning, yaw_at(record.waist, context.get_time())
        if record.following:
            trajectory = record.trajectory
            t = min(max(context.get_time(), trajectory.start_time()), trajectory.end_time())
            q = trajectory.value(t).ravel()
            if t < trajectory.end_time():
                v = trajectory.EvalDerivative(t, 1).ravel()
                a = trajectory.EvalDerivative(t, 2).ravel()
        tau = np.zeros(self._n)
        if self._digits is None or not self._holds_digits(record):
            tau[self._index] = dynamics.torques(q, v, a, yaw)[0]
        else:
            arm, digits = dynamics.torques_with_digits(q, v, a, yaw)
            tau[self._index], tau[self._digits] = arm[0], digits[0]
        if not self._arm:
            tau[self._index] = 0.0
        output.SetFromVector(tau)

    def _holds_digits(self, record: PlanRecord) -> bool:
        """Whether the digits are held for record's catch (its slant within max_slant_deg)."""
        if self._max_slant >= 180.0:
            return True
        if not record.following:
            return False
        last, slant = self._slant
        if last is not record:
            v_P = record.catch_velocity_P()
            slant = float(np.degrees(np.arccos(np.clip(-v_P[2] / np.linalg.norm(v_P), -1, 1))))
            self._slant = (record, slant)
        return slant <= self._max_slant
