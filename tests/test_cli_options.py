"""The batch commands' options in any combination (hypothesis): each is applied or the
combination refused in one line, never dropped; every JSON the command prints or writes parses
strictly (no NaN, no Infinity). Batches run without simulating (batch_fakes)."""

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
from batch_fakes import install_fake_sim
from helpers import run, strict_json
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from catchbot.batch import GRID_H, GRID_X, read_results
from catchbot.cli_common import CAMERA_BOUNDS
from catchbot.sensing import SensingConfig

SETTINGS = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
TARGETS = "test,x,h\n1,0.0,0.0\n2,0.2,0.14\n3,0.4,0.35\n"


def check_contract(status, out, err) -> None:
    assert status in (0, 1, 2), (status, out, err)
    assert "Traceback" not in err and "Traceback" not in out, err
    if status == 2:
        assert len(err.strip().splitlines()) == 1, err
        assert out == ""


def every_json(folder: Path) -> list:
    """Every .json file under folder, parsed strictly."""
    return [strict_json(p.read_text()) for p in sorted(folder.rglob("*.json"))]


COUNTS = st.one_of(st.none(), st.integers(-1, 4))
RANGES = st.one_of(
    st.none(),
    st.tuples(st.sampled_from([-0.1, 0.0, 0.1]), st.sampled_from([0.1, 0.2, 0.35])),
)


@pytest.fixture
def fake_sim(monkeypatch):
    return install_fake_sim(monkeypatch)


@SETTINGS
@given(
    nx=COUNTS,
    nh=COUNTS,
    x_range=RANGES,
    h_range=RANGES,
    file=st.booleans(),
    speed=st.sampled_from([None, 4.0, 5.2, 1e-320, 100.0]),
)
def test_grid_options_are_applied_or_refused(fake_sim, nx, nh, x_range, h_range, file, speed):
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        argv = ["grid", "--out", str(tmp / "out"), "--no-figures"]
        for option, value in (("--nx", nx), ("--nh", nh)):
            if value is not None:
                argv += [option, str(value)]
        for option, value in (("--x-range", x_range), ("--h-range", h_range)):
            if value is not None:
                argv += [option, *map(str, value)]
        if file:
            (tmp / "t.csv").write_text(TARGETS)
            argv += ["--throws", str(tmp / "t.csv")]
        if speed is not None:
            argv += ["--speed", repr(speed)]
        fake_sim.clear()
        status, out, err = run(argv)
        check_contract(status, out, err)
        grid_given = any(v is not None for v in (nx, nh, x_range, h_range))
        if file and grid_given or any(n is not None and n < 1 for n in (nx, nh)):
            assert status == 2 and fake_sim == []  # refused, nothing run
            return
        if speed is not None and not 0 < speed <= 30 or speed == 1e-320:
            assert status == 2 and ("speed" in err), err
            return
        assert status in (0, 1), err
        rows = read_results(tmp / "out" / "results.csv")
        (summary,) = every_json(tmp / "out")
        if file:
            assert len(rows) == summary["throws"] == 3
            return
        cols = len(GRID_X) if nx is None else nx
        heights = len(GRID_H) if nh is None else nh
        assert len(rows) == summary["throws"] == cols * heights  # every count applied
        xs = sorted({float(r["target_x"]) for r in rows})
        hs = sorted({float(r["target_h"]) for r in rows})
        if grid_given:  # every range applied (the default's where none is given)
            want_x = np.unique(np.linspace(*(x_range or (0.0, 0.4)), cols))
            want_h = np.unique(np.linspace(*(h_range or (0.0, 0.35)), heights))
            np.testing.assert_array_equal(xs, want_x)
            np.testing.assert_array_equal(hs, want_h)
        else:
            assert xs == list(GRID_X) and hs == list(GRID_H)


@SETTINGS
@given(
    throws=st.sampled_from([1, 3, 0, 2_000_000]),
    speeds=st.one_of(
        st.none(),
        st.sampled_from(
            [(3.0, 9.0), (5.2, 5.2), (3.0, 30.0), (100.0, 200.0), (5.0, 31.0), (0.0, 5.0)]
            + [(9.0, 3.0), (-1.0, 5.0), (1e-320, 5.0)]
        ),
    ),
)
def test_region_options_are_applied_or_refused_and_its_json_is_strict(fake_sim, throws, speeds):
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        argv = ["region", "--throws", str(throws), "--out", str(tmp / "out"), "--no-figures"]
        if speeds is not None:
            argv += ["--speed-range", *map(str, speeds)]
        fake_sim.clear()
        status, out, err = run(argv)
        check_contract(status, out, err)
        bad_speeds = speeds is not None and not 0 < speeds[0] <= speeds[1] <= 30
        if bad_speeds or not 1 <= throws <= 1_000_000:
            assert status == 2 and fake_sim == []
            return
        assert status == 0, err
        printed = strict_json(out[: out.index("\n}\n") + 2])
        (summary,) = every_json(tmp / "out")
        assert printed["throws"] == summary["throws"] == throws == len(fake_sim)
        low, high = speeds or (3.0, 9.0)
        rows = read_results(tmp / "out" / "results.csv")
        for r in rows:  # the speeds asked for
            v = math.dist([0, 0, 0], [float(r[f"v_WBall0_{k}"]) for k in range(3)])
            assert low - 1e-9 <= v <= high + 1e-9


@pytest.mark.parametrize("option", sorted(CAMERA_BOUNDS))
def test_the_camera_options_bounds_are_the_sensings_own(option):
    """CAMERA_BOUNDS (the flags' units) against SensingConfig.validate (SI): the ends pass,
    just outside them fails."""
    name, scale, low, high, _ = CAMERA_BOUNDS[option]

    def valid(value) -> bool:
        config = SensingConfig()
        setattr(config, name, scale * value)
        try:
            config.validate()
        except ValueError:
            return False
        return True

    assert valid(low) and valid(high)
    assert not valid(low - 1e-6 * max(1.0, abs(low))) and not valid(high * (1 + 1e-6))
