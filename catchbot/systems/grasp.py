"""The grasp: when the hand closes and opens (Appendix A)."""

import numpy as np
from pydrake.systems.framework import LeafSystem


class GraspSequencer(LeafSystem):
    """Closes every digit at t_catch - close_lead and opens them at t_catch + open_delay.

    Input ``catch``: [valid, t_catch, ...], the catch planned (CatchTrajectorySource's
    ``planned_catch``). Outputs ``hand_desired_state``:
    [q_d (n), v_d (n)] for the n digit actuators (rad, rad/s), the open positions before the
    close and after the open, the closed ones in between (v_d = 0); and ``closed``: [1] while
    the hand is commanded closed, else [0]. With no valid catch the hand stays open."""

    def __init__(self, open_q, closed_q, close_lead: float = 0.02, open_delay: float = 1.2):
        super().__init__()
        self._open = np.asarray(open_q, dtype=float)
        self._closed = np.asarray(closed_q, dtype=float)
        if self._open.shape != self._closed.shape:
            raise ValueError("open and closed digit positions must have the same size")
        self._close_lead, self._open_delay = close_lead, open_delay
        self._catch = self.DeclareVectorInputPort("catch", 8)
        n = self._open.size
        self.DeclareVectorOutputPort("hand_desired_state", 2 * n, self._calc_desired)
        self.DeclareVectorOutputPort("closed", 1, self._calc_closed)

    def is_closed(self, t: float, catch: np.ndarray) -> bool:
        if catch[0] < 0.5:
            return False
        t_catch = catch[1]
        return t_catch - self._close_lead <= t <= t_catch + self._open_delay

    def _calc_closed(self, context, output):
        output.SetAtIndex(0, float(self.is_closed(context.get_time(),
                                                  self._catch.Eval(context))))

    def _calc_desired(self, context, output):
        closed = self.is_closed(context.get_time(), self._catch.Eval(context))
        q = self._closed if closed else self._open
        output.SetFromVector(np.concatenate([q, np.zeros_like(q)]))
