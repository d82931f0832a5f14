"""A re-plan the motors cannot follow is refused (CatchTrajectorySource, where the scenario
applies the torque limits): the camera's late re-plan of the grid's test 3, 3 ms before the
catch, asked the shoulder for 8 x its limit. With the refusal the arm keeps the plan it has and
no motor reaches its limit; without it (the negative control) the plant clamps a motor."""

import numpy as np

import catchbot.systems.trajectory_source as trajectory_source
from catchbot.experiment import Throw, run_catch
from catchbot.scenario import load_scenario


def _peak_ratio(refuse: bool, monkeypatch) -> tuple[str, float]:
    monkeypatch.setattr(trajectory_source, "REFUSE_REPLANS_OVER_TORQUE_LIMITS", refuse)
    scenario = load_scenario("Camera")  # (the defaults apply the limits)
    result = run_catch(scenario, Throw.at_target(0.0, 0.14)).result
    return result.verdict, float(np.max(result.peak_torque_over_limit))


def test_a_late_replan_over_the_torque_limits_is_refused(monkeypatch):
    verdict, ratio = _peak_ratio(True, monkeypatch)
    assert verdict == "caught"
    assert ratio < 0.9  # every motor well within its limit, the catch's impact included
    _, unguarded = _peak_ratio(False, monkeypatch)
    assert unguarded >= 0.999  # a motor at its clamp: the spike the refusal prevents
