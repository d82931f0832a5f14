"""Fixtures shared across the test modules: the simulations several modules read, run once per
test session (each is a few seconds of simulation)."""

import numpy as np
import pytest

from catchbot.experiment import Throw, cached_catch_diagram, run_catch
from catchbot.scenario import load_scenario


@pytest.fixture(scope="session")
def centre_catch():
    """The grid's centre throw (test 15) with the default scenario: a CatchRun."""
    return run_catch(load_scenario(), Throw.at_target(0.2, 0.14))


@pytest.fixture(scope="session")
def _camera_catch_and_drag():
    """camera_catch, and at the end of each of its integrator steps (t s, the ball joint's
    translational damping (3) N s/m, the ball's velocity (3) m/s in W): an (N, 7) array."""
    scenario = load_scenario("Camera")
    built = cached_catch_diagram(scenario)  # the diagram run_catch uses (its seed aside)
    plant = built.plant
    body = plant.GetBodyByName("ball", built.ball)
    (joint,) = [plant.get_joint(i) for i in plant.GetJointIndices(built.ball)]
    trace = []

    def record(root_context):
        context = plant.GetMyContextFromRoot(root_context)
        v = plant.EvalBodySpatialVelocityInWorld(context, body).translational()
        trace.append([root_context.get_time(), *joint.GetDampingVector(context)[3:], *v])

    run = run_catch(scenario, Throw.at_target(0.2, 0.14), after_each_step=record)
    return run, np.array(trace)


@pytest.fixture(scope="session")
def camera_catch(_camera_catch_and_drag):
    """The grid's centre throw in air, seen by the Camera scenario's camera (seed 0)."""
    return _camera_catch_and_drag[0]


@pytest.fixture(scope="session")
def camera_drag_trace(_camera_catch_and_drag):
    """camera_catch's (N, 7) trace of the ball joint's damping and the ball's velocity."""
    return _camera_catch_and_drag[1]
