"""A camera's view of the ball: its position at a rate, late, noisy, some samples lost."""

import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

MEASUREMENT_SIZE = 5  # [valid, t_taken, p_WBall (3)]
KEEP = 64  # samples kept (more than any latency / period needs)


@dataclasses.dataclass(frozen=True)
class Samples:
    """The samples taken so far (newest last, at most KEEP): (k, t_taken s, p_WBall m)."""

    taken: tuple = ()

    def __deepcopy__(self, memo):
        return self  # immutable: Drake copies the state at every update, a copy may share it


class BallCamera(LeafSystem):
    """The ball's position as a camera reports it.

    Input ``ball_state``: the plant's state of the free ball, [quat (4), p_WBall (3), w (3),
    v (3)]. Output ``measurement``: [valid, t_taken (s), p_WBall (3) (m)], the newest sample
    delivered by now (taken at least latency_s ago); valid = 0 before the first. Sample k is
    taken at k / rate_hz with noise N(0, noise_m^2) per axis and lost with probability dropout,
    both drawn from numpy's generator seeded with (seed, k): the same seed, the same samples,
    whatever else the run does. The seed is a numeric parameter of the context (set_seed)."""

    def __init__(self, rate_hz: float, latency_s: float, noise_m: float, dropout: float, seed: int):
        super().__init__()
        self._period, self._latency = 1.0 / rate_hz, latency_s
        self._noise, self._dropout = noise_m, dropout
        # The seed is a parameter of the context, not of the system: one diagram serves every
        # throw of a batch (each throw draws its own noise).
        self._seed = self.DeclareNumericParameter(BasicVector([float(int(seed))]))
        self._state = self.DeclareVectorInputPort("ball_state", 13)
        self._samples = self.DeclareAbstractState(AbstractValue.Make(Samples()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._take)
        self.DeclareVectorOutputPort(
            "measurement",
            MEASUREMENT_SIZE,
            self._calc,
            prerequisites_of_calc={self.time_ticket(), self.abstract_state_ticket(self._samples)},
        )

    def set_seed(self, context, seed: int) -> None:
        """The seed of the samples drawn in this (the camera's) context; 0 <= seed < 2^53."""
        if not 0 <= int(seed) < 2**53:
            raise ValueError(f"a camera's seed must be in [0, 2^53), got {seed}")
        context.get_mutable_numeric_parameter(self._seed).SetAtIndex(0, float(int(seed)))

    def seed(self, context) -> int:
        return int(context.get_numeric_parameter(self._seed).GetAtIndex(0))

    def _take(self, context, state):
        taken = context.get_abstract_state(self._samples).get_value().taken
        k = taken[-1][0] + 1 if taken else 0
        rng = np.random.default_rng([self.seed(context), k])
        lost = rng.random() < self._dropout
        noise = rng.normal(0.0, self._noise, 3)
        p = None if lost else self._state.Eval(context)[4:7] + noise
        taken = (taken + ((k, context.get_time(), p),))[-KEEP:]
        state.get_mutable_abstract_state(self._samples).set_value(Samples(taken))
        return EventStatus.Succeeded()

    def _calc(self, context, output):
        now = context.get_time()
        for _, t, p in reversed(context.get_abstract_state(self._samples).get_value().taken):
            if p is not None and t + self._latency <= now + 1e-9:
                output.SetFromVector(np.concatenate([[1.0, t], p]))
                return
        output.SetFromVector(np.zeros(MEASUREMENT_SIZE))


__all__ = ["BallCamera", "MEASUREMENT_SIZE", "Samples"]
