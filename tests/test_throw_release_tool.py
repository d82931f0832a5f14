"""tools/studies/throw_release.py, the throw's release seen step by step: its ball is the run's
(the speed at the last touch is CatchResult's, measured from other logs), the palm pushes the
ball until the release and not after it (the ball leaves by contact), and its table prints."""

import numpy as np
from helpers import load_study_tool

from catchbot.experiment import Throw
from catchbot.scenario import load_scenario


def _tool():
    return load_study_tool("throw_release")


def test_the_release_seen_step_by_step_is_the_runs(capsys):
    tool = _tool()
    run, steps = tool.record_release(load_scenario("ThrowBack"), Throw.at_target(0.0, 0.14))
    r = run.result
    assert r.verdict in ("thrown", "throw_missed") and r.throw_release_time_s is not None
    t = np.array([s[0] for s in steps])
    after = int(np.searchsorted(t, r.throw_release_time_s))
    speed = np.linalg.norm(steps[after][2])
    assert abs(speed - r.throw_release_speed_m_s) < 0.01 * r.throw_release_speed_m_s
    # In the swing, 20-40 ms before the release, the palm pushes; 5 ms after, nothing touches.
    before = [s[5] for s in steps if -0.04 <= s[0] - r.throw_release_time_s <= -0.02]
    assert before and all(np.linalg.norm(f.get("palm", np.zeros(3))) > 1.0 for f in before)
    assert not any(s[5] for s in steps if 0.005 <= s[0] - r.throw_release_time_s <= 0.01)
    assert tool.main(["--target", "0", "0.14", "--window", "0.01"]) == 0
    out = capsys.readouterr().out
    assert "release at" in out and "landed" in out
