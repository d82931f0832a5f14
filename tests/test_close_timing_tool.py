"""tools/studies/close_timing.py, when the ball touched the hand against the close command: its
close command is the one the run's own log shows (the grasp's `closed` output), and its table
counts a touch before the close (negative control: a touch moved 30 ms earlier)."""

import dataclasses

import numpy as np
from helpers import load_study_tool

from catchbot.scenario import load_scenario


def _tool():
    return load_study_tool("close_timing")


def test_the_touch_after_the_close_is_the_logs_and_an_early_touch_is_counted(centre_catch):
    tool = _tool()
    r = centre_catch.result
    row = {k: "" if v is None else str(v) for k, v in dataclasses.asdict(r).items()}
    lead = load_scenario().grasp.close_lead_s
    [(group, after_ms, closure)] = tool.timing_rows([row], lead)
    t_closed = centre_catch.t[np.flatnonzero(centre_catch.hand_closed > 0.5)[0]]
    assert group == "caught"
    assert abs(after_ms - 1e3 * (r.impact_time_s - t_closed)) <= 1.0  # ms: the 1 ms logs
    assert 0.0 < after_ms < 1e3 * lead + 5.0
    assert closure == r.digit_closure_at_arrival
    early = dict(row, verdict="dropped", loss_cause="bounce")
    early["impact_time_s"] = str(r.impact_time_s - 0.03)
    lines = tool.summary(tool.timing_rows([row, early], lead))
    assert lines[1].startswith("caught | 1 | 0 |")
    assert lines[2].startswith("lost | 1 | 1 |") and lines[3].startswith("lost: bounce | 1 | 1 |")
    assert tool.timing_rows([dict(row, verdict="unreachable")], lead) == []
