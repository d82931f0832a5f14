"""The joint torques a planned motion needs: inverse dynamics of the arm's model (Drake's
``MultibodyPlant.CalcInverseDynamics`` with gravity, on sdf/catchbot_arm.sdf welded as the
catch welds it), along a joint trajectory, against the motors' limits. With ``waist`` the arm is
on the body turning at the waist (sdf/body.sdf's ``waist_yaw``, as the scene builds it), and the
arm's torques count the trunk's turn too.

Used by the planner to prefer catch plans within the torque limits when the scenario applies
them (``Scenario.apply_torque_limits``), and by the arm's feedforward (catchbot.systems.
ArmFeedforward, at every step). What the motion alone needs: the ball's impact and its weight
in the hand (0.12 kg, under 1 N m at any joint) are not in it."""

import functools
import math

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import MultibodyForces

from catchbot.arm_model import add_body, load_hand, model_path, set_hand, weld_arm
from catchbot.kinematics import JOINT_NAMES

#: How many instants of a plan the torque check samples (the reach's peak lies between a
#: cubic's ends; 60 samples over a 2 s plan put one every ~33 ms).
PLAN_SAMPLES = 60


class ArmDynamics:
    """Inverse dynamics of the arm (its six joints; the digits held open, at rest): welded at
    the shoulder, or with ``waist`` on the body turning about the waist's axis (the joint's
    range does not matter to the inverse dynamics)."""

    def __init__(self, waist: bool = False):
        self._plant = MultibodyPlant(0.0)
        parser = Parser(self._plant)
        self._arm = parser.AddModels(model_path("catchbot_arm.sdf"))[0]
        self._waist = None
        if waist:
            body = add_body(self._plant, parser, waist_limit_rad=math.pi)
            weld_arm(self._plant, self._arm, self._plant.GetFrameByName("body", body))
            self._waist = self._plant.GetJointByName("waist_yaw")
        else:
            weld_arm(self._plant, self._arm)
        self._plant.Finalize()
        self._context = self._plant.CreateDefaultContext()
        set_hand(self._plant, self._context, self._arm, load_hand(), closed=False)
        joints = [self._plant.GetJointByName(n, self._arm) for n in JOINT_NAMES]
        self._q_index = np.array([j.position_start() for j in joints])
        self._v_index = np.array([j.velocity_start() for j in joints])
        # Each digit's coupled joints as one coordinate, its proximal angle: the generalized
        # force on it is the proximal joint's torque plus each coupled joint's times its
        # multiplier (virtual work of q_dependent = multiplier * q_proximal).
        hand = load_hand()
        self._digit_coupling = np.zeros((len(hand), self._plant.num_velocities()))
        for k, digit in enumerate(hand):
            for name, m in ((digit.joint, 1.0), *zip(digit.dependent_joints, digit.multipliers)):
                joint = self._plant.GetJointByName(name, self._arm)
                self._digit_coupling[k, joint.velocity_start()] = m
        # Reused by every call (the feedforward calls at every step): the full state's
        # buffers, the digits' entries staying at their open, resting values.
        self._positions = self._plant.GetPositions(self._context).copy()
        self._v = np.zeros(self._plant.num_velocities())
        self._vdot = np.zeros(self._plant.num_velocities())
        self._forces = MultibodyForces(self._plant)

    def torques(self, q, qdot, qddot, yaw=None) -> np.ndarray:
        """(N, 6) N m: the arm joints' torques that give accelerations qddot (N, 6) rad/s^2 at
        q (N, 6) rad, qdot (N, 6) rad/s, gravity included (JOINT_NAMES order). With a waist,
        yaw (N, 3): the trunk's yaw (rad), its rate (rad/s) and acceleration (rad/s^2) at
        each instant (None: still at 0)."""
        return self._inverse_dynamics(q, qdot, qddot, yaw)[:, self._v_index]

    def torques_with_digits(self, q, qdot, qddot, yaw=None) -> tuple[np.ndarray, np.ndarray]:
        """((N, 6), (N, n_digits)) N m: as torques, and the torque on each digit's proximal
        joint (sdf/hand.yaml's order) that holds the open digit still in the palm as the arm
        moves so, gravity included (its coupled joints' torques carried by the coupling)."""
        tau = self._inverse_dynamics(q, qdot, qddot, yaw)
        return tau[:, self._v_index], tau @ self._digit_coupling.T

    def _inverse_dynamics(self, q, qdot, qddot, yaw=None) -> np.ndarray:
        """(N, num_velocities) N m: every joint's torque, the digits open and still."""
        plant, context, forces = self._plant, self._context, self._forces
        q, qdot, qddot = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qdot, qddot))
        if yaw is not None and self._waist is None:
            raise ValueError("a yaw needs ArmDynamics(waist=True)")
        if self._waist is not None:  # (the buffers keep the last call's yaw: set it each time)
            yaw = np.zeros((len(q), 3)) if yaw is None else np.atleast_2d(np.asarray(yaw, float))
            iq, iv = self._waist.position_start(), self._waist.velocity_start()
        out = np.empty((len(q), plant.num_velocities()))
        for i in range(len(q)):
            self._positions[self._q_index] = q[i]
            self._v[self._v_index] = qdot[i]
            self._vdot[self._v_index] = qddot[i]
            if yaw is not None:
                self._positions[iq], self._v[iv], self._vdot[iv] = yaw[i]
            plant.SetPositions(context, self._positions)
            plant.SetVelocities(context, self._v)
            plant.CalcForceElementsContribution(context, forces)  # gravity
            out[i] = plant.CalcInverseDynamics(context, self._vdot, forces)
        return out

    def trajectory_torques(
        self, q_of_t, t0: float, t1: float, samples: int = PLAN_SAMPLES
    ) -> np.ndarray:
        """(samples, 6) N m along a joint trajectory (a PiecewisePolynomial) from t0 to t1 (s)."""
        times = np.linspace(t0, t1, samples)
        return self.torques(
            q_of_t.vector_values(times).T,
            q_of_t.derivative(1).vector_values(times).T,
            q_of_t.derivative(2).vector_values(times).T,
        )


@functools.cache
def shared_arm_dynamics(waist: bool = False) -> ArmDynamics:
    """One ArmDynamics per process and waist (it depends only on the models)."""
    return ArmDynamics(waist)


def plan_torque_ratio(q_of_t, t0: float, t1: float, limits) -> float:
    """The largest |torque| / limit (limits: N m, JOINT_NAMES order) a joint trajectory needs
    between t0 and t1 (s)."""
    tau = shared_arm_dynamics().trajectory_torques(q_of_t, t0, t1)
    return float((np.abs(tau) / np.asarray(limits, dtype=float)).max())


__all__ = ["ArmDynamics", "plan_torque_ratio", "shared_arm_dynamics"]
