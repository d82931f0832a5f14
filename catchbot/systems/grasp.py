"""The grasp: when the hand closes and opens (Appendix A)."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from catchbot.contract import NO_PLAN, PlanRecord, declare_typed_input


class GraspSequencer(LeafSystem):
    """Closes every digit when the plan's catch phases say the hand closes, keeps it closed to
    the release, and opens it by the phases' `open` time.

    Input ``plan`` (abstract): the PlanRecord the arm follows (CatchTrajectorySource's
    ``plan``; its ``phases``: close, release, open, s), NO_PLAN while the arm follows none. Outputs
    ``hand_desired_state``: [q_d (n), v_d (n)] for the n digit actuators (rad, rad/s): open
    while there is no plan, the pre-shape (preshape_q, open by default) from the plan to the
    close, closed from the close on (a step, as in Appendix A), then back to open
    along a cubic from the release to the open time (a step when they are equal, as in the
    thesis); and ``closed``: [1] while the hand is commanded closed, until the release
    starts, else [0]. With no plan the hand stays open.

    Why the release is not a step: the palm faces down at the drop, so the ball lies on the
    closed fingers, and fingers snapping open fling it sideways at about 1 m/s, out of the bin
    for some throws; opening over 0.2 s lets it roll off."""

    def __init__(self, open_q, closed_q, preshape_q=None):
        super().__init__()
        self._open = np.asarray(open_q, dtype=float)
        self._closed = np.asarray(closed_q, dtype=float)
        self._preshape = self._open if preshape_q is None else np.asarray(preshape_q, dtype=float)
        if not self._open.shape == self._closed.shape == self._preshape.shape:
            raise ValueError("open, closed and pre-shape digit positions must have the same size")
        n = self._open.size
        # The held states' outputs, [q; 0], made once (they are most of the calls).
        self._held = {
            name: np.concatenate([q, np.zeros(n)])
            for name, q in (
                ("open", self._open),
                ("closed", self._closed),
                ("preshape", self._preshape),
            )
        }
        self._plan = declare_typed_input(self, "plan", NO_PLAN, PlanRecord)
        self.DeclareVectorOutputPort("hand_desired_state", 2 * n, self._calc_desired)
        self.DeclareVectorOutputPort("closed", 1, self._calc_closed)

    @staticmethod
    def is_closed(t: float, plan: PlanRecord) -> bool:
        """Whether the hand is commanded closed at t (s) for the PlanRecord plan."""
        return plan.following and plan.phases.close <= t <= plan.phases.release

    def _calc_closed(self, context, output):
        output.SetAtIndex(0, float(self.is_closed(context.get_time(), self._plan.Eval(context))))

    def _calc_desired(self, context, output):
        t, plan = context.get_time(), self._plan.Eval(context)
        held = "open"
        if self.is_closed(t, plan):
            held = "closed"
        elif plan.following and t < plan.phases.close:
            held = "preshape"
        elif plan.following and plan.phases.open > plan.phases.release:
            duration = plan.phases.open - plan.phases.release
            s = (t - plan.phases.release) / duration  # 0..1 over the release
            if 0.0 < s < 1.0:
                blend = 3.0 * s * s - 2.0 * s * s * s
                q = self._closed + (self._open - self._closed) * blend
                v = (self._open - self._closed) * 6.0 * s * (1.0 - s) / duration
                output.SetFromVector(np.concatenate([q, v]))
                return
        output.SetFromVector(self._held[held])
