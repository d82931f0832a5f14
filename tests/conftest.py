"""Fixtures shared across the test modules: the simulations several modules read, run once per
test session (each is a few seconds of simulation)."""

import pytest

from catchbot.experiment import Throw, run_catch
from catchbot.scenario import load_scenario


@pytest.fixture(scope="session")
def centre_catch():
    """The grid's centre throw (test 15) with the default scenario: a CatchRun."""
    return run_catch(load_scenario(), Throw.at_target(0.2, 0.14))


@pytest.fixture(scope="session")
def camera_catch():
    """The grid's centre throw in air, seen by the Camera scenario's camera (seed 0)."""
    return run_catch(load_scenario("Camera"), Throw.at_target(0.2, 0.14))
