"""What a camera gives (systems.camera), the filter on it (systems.ball_filter) against the true
flight, and a catch from it, re-planned during the flight."""

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from catchbot.arm_model import model_path, set_ball
from catchbot.ballistics import thesis_throw
from catchbot.contact import BALL_RADIUS
from catchbot.drag import AirDrag, DragConfig, drag_plane_crossing
from catchbot.estimation import FlightModel
from catchbot.systems import BallCamera, BallFilter

MASS = 0.12
AIR = DragConfig(enabled=True)


def _camera_samples(seed, rate=100.0, latency=0.03, noise=0.005, dropout=0.0, until=2.0):
    """The camera watching a ball held at p = (0.1, 0.2, 0.3): its output every 1 ms."""
    camera = BallCamera(rate, latency, noise, dropout, seed)
    context = camera.CreateDefaultContext()
    state = np.zeros(13)
    state[0], state[4:7] = 1.0, [0.1, 0.2, 0.3]
    camera.get_input_port().FixValue(context, state)
    simulator = Simulator(camera, context)
    out = []
    for t in np.arange(0.0005, until, 0.001):
        simulator.AdvanceTo(t)
        out.append((t, camera.get_output_port().Eval(context).copy()))
    return out


def test_the_camera_reports_at_its_rate_late_and_noisy():
    out = _camera_samples(seed=1)
    for t, z in out:
        if t < 0.03:
            assert z[0] == 0.0  # nothing delivered before the latency has passed
        else:
            assert z[0] == 1.0 and t - 0.03 - 0.01 - 1e-9 <= z[1] <= t - 0.03 + 1e-9
    taken = sorted({z[1] for _, z in out if z[0]})
    np.testing.assert_allclose(np.diff(taken), 0.01, atol=1e-12)  # 100 Hz
    p = np.array([z[2:] for _, z in out if z[0]])
    unique = np.unique(p, axis=0)
    assert np.abs(unique.mean(axis=0) - [0.1, 0.2, 0.3]).max() < 0.002
    assert unique.std(axis=0) == pytest.approx([0.005] * 3, rel=0.2)


def test_the_camera_is_seeded_and_drops_what_it_is_told_to():
    a = [z for _, z in _camera_samples(seed=7, until=0.5)]
    b = [z for _, z in _camera_samples(seed=7, until=0.5)]
    c = [z for _, z in _camera_samples(seed=8, until=0.5)]
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    lossy = _camera_samples(seed=2, dropout=0.5, until=3.0)
    delivered = len({z[1] for _, z in lossy if z[0]})
    assert 0.35 < delivered / 297 < 0.65  # about half of the 297 samples taken by 2.97 s


def test_the_filter_on_a_camera_predicts_the_catch_of_a_ball_in_air():
    """A ball thrown in air (AirDrag on the plant), seen by the camera (100 Hz, 30 ms, 5 mm),
    filtered with drag: 0.3 s before it crosses the catch plane the predicted crossing is
    within 10 mm of the true one (the drag flight solved without a time step)."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 1e-3)
    ball = Parser(plant).AddModels(model_path("ball.sdf"))[0]
    plant.Finalize()
    body = plant.GetBodyByName("ball", ball)
    drag = builder.AddSystem(AirDrag(body, AIR, BALL_RADIUS))
    builder.Connect(plant.get_state_output_port(ball), drag.get_input_port())
    builder.Connect(drag.get_output_port(), plant.get_applied_spatial_force_input_port())
    camera = builder.AddSystem(BallCamera(100.0, 0.03, 0.005, 0.0, seed=0))
    builder.Connect(plant.get_state_output_port(ball), camera.get_input_port())
    ball_filter = builder.AddSystem(
        BallFilter(FlightModel(k=AIR.k(MASS, BALL_RADIUS)), 0.005, 1e-3)
    )
    builder.Connect(camera.get_output_port(), ball_filter.get_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    p0, v0 = thesis_throw(0.2, 0.14)
    set_ball(
        plant,
        plant.GetMyMutableContextFromRoot(context),
        ball,
        p0,
        v0 - 0.5e-3 * np.array([0.0, 0.0, -9.81]),
    )
    t_cross, p_cross = drag_plane_crossing(p0, v0, MASS, BALL_RADIUS, AIR, 0.35)
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(t_cross - 0.3)
    catch = ball_filter.get_output_port().Eval(ball_filter.GetMyContextFromRoot(context))
    assert catch is not None
    assert abs(catch.t - t_cross) < 0.005
    assert np.linalg.norm(catch.p_W - p_cross) < 0.010
    assert 0.0 < catch.sigma_m < 0.010 and catch.estimate is not None
    assert ball_filter.error(ball_filter.GetMyContextFromRoot(context)) is None


def test_a_camera_catch_in_air_is_caught_with_re_plans(camera_catch):
    r = camera_catch.result
    assert r.verdict == "caught" and r.first_touch == "palm"
    assert r.replans > 0
    # The plan the arm last followed put the palm where the ball in air arrives, not where a
    # vacuum would have it (2.8 cm higher).
    assert abs(r.catch_point_m[2] - (0.14 - 0.028)) < 0.01
    # Measured: the last plan's catch point 3.7 mm from the ball then (re-plans wait for 5 mm);
    # the filter's prediction 3.9 / 2.2 / 0.9 mm off 0.5 / 0.3 / 0.1 s before the contact.
    assert r.catch_prediction_error_mm < 10.0
    errors = r.prediction_error_by_lead_mm
    assert set(errors) == {"0.5", "0.3", "0.1"} and errors["0.3"] < 10.0
    assert errors["0.1"] <= errors["0.5"]


def test_the_prediction_errors_are_read_from_the_predictions_and_the_logged_path():
    from catchbot.metrics import plane_crossing_point, prediction_errors
    from catchbot.prediction import PredictedCatch

    t = np.array([0.0, 0.1, 0.2])
    p = np.array([[0.0, 0.55, 0.0], [0.0, 0.45, 0.1], [0.0, 0.25, 0.2]])
    time, point = plane_crossing_point(t, p, 0.35)
    assert time == pytest.approx(0.15) and point == pytest.approx([0.0, 0.35, 0.15])
    assert plane_crossing_point(t, p, 0.1) is None
    history = [
        PredictedCatch(0.7, [0.0, 0.35, 0.17], [0, -4, 0], made_at=0.05),
        PredictedCatch(0.7, [0.0, 0.35, 0.152], [0, -4, 0], made_at=0.45),
    ]
    errors = prediction_errors(history, 0.7, point)
    assert errors["0.5"] == pytest.approx(20.0) and errors["0.1"] == pytest.approx(2.0)
    assert prediction_errors([], 0.7, point) == {"0.5": None, "0.3": None, "0.1": None}


def test_each_throw_draws_its_own_noise_from_the_scenario_seed():
    from catchbot.experiment import Throw, throw_seed

    centre, side = Throw.at_target(0.2, 0.14), Throw.at_target(0.1, 0.14)
    assert throw_seed(0, centre) == throw_seed(0, Throw.at_target(0.2, 0.14))
    assert len({throw_seed(0, centre), throw_seed(1, centre), throw_seed(0, side)}) == 3


def test_the_filter_waits_for_a_sure_catch_and_its_deviation_shrinks(camera_catch):
    """The first catch handed on has a deviation of at most the scenario's 20 mm; the
    deviations shrink as measurements come in; and the error 0.1 s before the contact is
    within three of the filter's deviations then (a filter that believes itself)."""
    predictions = camera_catch.predictions
    assert len(predictions) > 20
    sigma = np.array([c.sigma_m for c in predictions])
    assert sigma[0] <= 0.020 and sigma[-1] < 0.25 * sigma[0]
    assert np.all(np.diff(sigma) < 1e-4)  # every fused measurement adds information
    t_contact, (_, crossing) = camera_catch.result.impact_time_s, camera_catch.crossing
    late = [c for c in predictions if c.made_at <= t_contact - 0.1][-1]
    assert np.linalg.norm(late.p_W - crossing) < 3.0 * late.sigma_m
    assert all(c.estimate is not None and c.made_at >= c.estimate.t for c in predictions)


def test_a_camera_catch_has_its_prediction_figure_and_an_exact_one_none(
    camera_catch, centre_catch, tmp_path
):
    from catchbot.plots import plot_catch

    written = {p.name for p in plot_catch(camera_catch, tmp_path / "camera")}
    assert "prediction_error.png" in written
    assert (tmp_path / "camera" / "prediction_error.png").stat().st_size > 10_000
    written = {p.name for p in plot_catch(centre_catch, tmp_path / "exact")}
    assert "prediction_error.png" not in written and "position_error.png" in written
