"""The grasp: when the hand closes and opens (Appendix A)."""

import numpy as np
from pydrake.systems.framework import LeafSystem


class GraspSequencer(LeafSystem):
    """Closes every digit at t_catch - close_lead and opens them at t_catch + open_delay.

    Input ``catch``: [valid, t_catch, ...], the catch planned (CatchTrajectorySource's
    ``planned_catch``). Outputs ``hand_desired_state``: [q_d (n), v_d (n)] for the n digit
    actuators (rad, rad/s): open before the close, closed from the close on (a step, as in
    Appendix A), then back to open along a cubic over ``open_duration`` seconds from the
    release (0 for the thesis's step); and ``closed``: [1] while the hand is commanded closed,
    until the release starts, else [0]. With no valid catch the hand stays open.

    Why the release is not a step: the palm faces down at the drop, so the ball lies on the
    closed fingers, and fingers snapping open fling it sideways at about 1 m/s, out of the bin
    for some throws; opening over 0.2 s lets it roll off."""

    def __init__(self, open_q, closed_q, close_lead: float = 0.02, open_delay: float = 1.2,
                 open_duration: float = 0.2):
        super().__init__()
        self._open = np.asarray(open_q, dtype=float)
        self._closed = np.asarray(closed_q, dtype=float)
        if self._open.shape != self._closed.shape:
            raise ValueError("open and closed digit positions must have the same size")
        self._close_lead, self._open_delay = close_lead, open_delay
        self._open_duration = open_duration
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
        t, catch = context.get_time(), self._catch.Eval(context)
        q, v = self._open, np.zeros_like(self._open)
        if self.is_closed(t, catch):
            q = self._closed
        elif catch[0] > 0.5 and self._open_duration > 0.0:
            s = (t - catch[1] - self._open_delay) / self._open_duration  # 0..1 over the release
            if 0.0 < s < 1.0:
                blend = 3.0 * s * s - 2.0 * s * s * s
                q = self._closed + (self._open - self._closed) * blend
                v = (self._open - self._closed) * 6.0 * s * (1.0 - s) / self._open_duration
        output.SetFromVector(np.concatenate([q, v]))
