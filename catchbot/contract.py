"""The values that flow on the catch diagram's abstract ports, each frozen once made, each with a
real "nothing yet" value, and the helpers that declare those ports with their value types.

    catch  (BallPredictor, BallFilter -> CatchTrajectorySource): a PredictedCatch, or NoCatch
    plan   (CatchTrajectorySource -> GraspSequencer, ArmFeedforward): a PlanRecord

pydrake holds every Python value as ``Value[object]``, so Drake's own port checks cannot tell
one Python type from another; an input declared here checks the value it reads against its type
and says which port got what (a wiring mistake fails at the first read, not as a wrong catch)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.trajectories import PiecewisePolynomial

from catchbot.kinematics import R_W_T
from catchbot.planning import CatchPlan, TaskPathFollower
from catchbot.prediction import PredictedCatch
from catchbot.throwing import ThrowPhases
from catchbot.yaw import turn_vectors


@dataclasses.dataclass(frozen=True)
class NoCatch:
    """No catch is predicted (yet) on a ``catch`` port: the ball is not measured yet, does not
    reach the catch plane, or is not known well enough. ``reason`` says which."""

    reason: str = "nothing measured yet"

    def __deepcopy__(self, memo):
        return self  # immutable: Drake's state copies may share it


#: The ``catch`` ports' value before any prediction.
NO_CATCH = NoCatch()


@dataclasses.dataclass(frozen=True)
class CatchPhases:
    """When each phase of a catch starts (s, simulation time), from one scenario and one
    predicted catch time (Scenario.phases is their one owner): the hand closes, the ball
    arrives, the arm stops holding the catch pose, reaches the drop pose, the hand starts to
    open (the release) and is open. With a throw (``throw``, its own phases): the arm reaches
    the wind-up pose at at_drop, and the digits open from `release` to `open`, the ball's
    release."""

    close: float
    catch: float
    hold_end: float
    at_drop: float
    release: float
    open: float
    throw: ThrowPhases | None = None

    @property
    def release_delay(self) -> float:
        """s from the catch to the release (the hand's own clock)."""
        return self.release - self.catch


@dataclasses.dataclass(frozen=True)
class PlanRecord:
    """The plan the trajectory source follows, the catch it was made for and the catch's
    phases; made whole at each plan (a re-plan makes a new record). NO_PLAN: nothing yet."""

    seen: PredictedCatch | NoCatch  # the last catch input acted on (planned for or not)
    catch: PredictedCatch | NoCatch  # the catch `plan` was made for (on `seen`'s path)
    plan: CatchPlan | None  # the plan followed; a failed one only while none has succeeded
    planned_at: float  # s
    # q(t) the arm follows (plan.trajectory()), None while it holds its start pose.
    trajectory: PiecewisePolynomial | TaskPathFollower | None = None
    replans: int = 0  # plans made while one was being followed
    phases: CatchPhases | None = None  # of the catch `plan` goes to (scenario.phases)
    on_plane: bool = True  # the catch is where the ball crosses the plane (else on its path)
    # The throw after the catch (catchbot.throwing.plan.ThrowPlan), None without one.
    throw: object = None
    # The waist's turn the plan was made for (catchbot.planning.waist.WaistTurn: the plan is in
    # the turned trunk's frame), and the waist's yaw over time (rad); None: no turn.
    waist_turn: object = None
    waist: PiecewisePolynomial | None = None

    @property
    def waist_yaw(self) -> float:
        """rad: the turn of the trunk the plan was made for (0: none)."""
        return 0.0 if self.waist_turn is None else self.waist_turn.yaw

    @property
    def following(self) -> bool:
        """Whether the arm follows the plan (False: it holds its start pose)."""
        return self.trajectory is not None

    def catch_velocity_P(self) -> np.ndarray:
        """m/s: the catch's ball velocity in the palm frame of the plan's catch pose (a
        following record's)."""
        R_TP = self.plan.task.X_TP_catch[:3, :3]
        v_W = turn_vectors(np.asarray(self.catch.v_W, dtype=float), -self.waist_yaw)
        return R_TP.T @ (R_W_T.T @ v_W)

    def __deepcopy__(self, memo):
        # Never changed once made, so a copy may share it: Drake copies the state at every
        # unrestricted update, and copying a plan of thousands of IK samples at 1 kHz cost half
        # the simulation's time.
        return self


#: The ``plan`` port's value while the arm follows no plan.
NO_PLAN = PlanRecord(seen=NO_CATCH, catch=NO_CATCH, plan=None, planned_at=-math.inf)


class TypedInput:
    """An abstract input port with its value's type: ``Eval`` returns the value, and raises a
    TypeError naming the port and the type it got when the value is not one of ``types``."""

    def __init__(self, port, types: tuple[type, ...]):
        self.port, self.types = port, types

    def Eval(self, context):
        value = self.port.Eval(context)
        if not isinstance(value, self.types):
            allowed = " or ".join(t.__name__ for t in self.types)
            raise TypeError(
                f"{self.port.get_system().get_name()}'s input {self.port.get_name()!r} got a "
                f"{type(value).__name__}; it takes a {allowed}"
            )
        return value


def declare_typed_input(system, name: str, nothing, *types: type) -> TypedInput:
    """Declares system's abstract input `name` whose model value is `nothing` (the "nothing
    yet" value, one of `types`)."""
    assert isinstance(nothing, types), (nothing, types)
    return TypedInput(system.DeclareAbstractInputPort(name, AbstractValue.Make(nothing)), types)


def declare_typed_output(system, name: str, nothing, calc, prerequisites_of_calc=None):
    """Declares system's abstract output `name`, allocated with the "nothing yet" value."""
    kwargs = (
        {} if prerequisites_of_calc is None else {"prerequisites_of_calc": prerequisites_of_calc}
    )
    return system.DeclareAbstractOutputPort(
        name, lambda: AbstractValue.Make(nothing), calc, **kwargs
    )


__all__ = [
    "NO_CATCH",
    "NO_PLAN",
    "CatchPhases",
    "NoCatch",
    "PlanRecord",
    "PredictedCatch",
    "TypedInput",
    "declare_typed_input",
    "declare_typed_output",
]
