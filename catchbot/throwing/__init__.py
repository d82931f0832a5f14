"""Throwing the caught ball back (thesis section 7.2): the release state that lands it on a
target, with drag when the air has it (release), the joint-space swing that reaches it within
the arm's ranges, speeds and torques (swing), the throw's plan joined to the catch's (plan) and
its settings and phase times (config). Pure math; no systems.

    config    ThrowConfig, ThrowPhases, throw_phases
    release   plan_release, vacuum_speed, flight_to_height, ReleasePlan
    swing     release_configuration, plan_swing, Swing
    plan      ThrowPlanner, ThrowPlan, join
    measure   what a run's logs say of the throw (throw_outcome)
"""

from catchbot.throwing.config import MAX_TARGET_DISTANCE_M, ThrowConfig, ThrowPhases, throw_phases

__all__ = ["MAX_TARGET_DISTANCE_M", "ThrowConfig", "ThrowPhases", "throw_phases"]
