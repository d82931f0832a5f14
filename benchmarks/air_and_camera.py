"""What air drag does to the thesis's throw, and what the ball filters make of a camera's view
of it: the drag flight's crossing of the catch plane against the vacuum's, and on 20 seeded
noisy flights (5 mm, 100 Hz) the error of each filter's predicted crossing 0.3 s before it;
and what 5 mm at 100 Hz allows at all: on --flights noisy flights to the grid's points (200 by
default), the drag filter with and without process noise predicting from the measurements up
to 0.33 s before the crossing (the 0.3 s lead and the camera's 30 ms latency), with the
binomial standard error of the fraction under 10 mm. Prints figures; asserts nothing
(tests/test_drag.py and tests/test_estimation.py do).

    python benchmarks/air_and_camera.py [--flights 2000]
"""

import argparse
import math

import numpy as np

from catchbot.ballistics import plane_crossing, thesis_throw
from catchbot.contact import BALL_RADIUS
from catchbot.drag import DragConfig, drag_plane_crossing
from catchbot.estimation import FlightModel, noisy_flight, predicted_crossing, track

MASS = 0.12  # kg, the thesis's ball


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--flights",
        type=int,
        default=200,
        help="noisy flights for what the sensor allows (default 200)",
    )
    flights = parser.parse_args(argv).flights
    if flights < 1:
        parser.error(f"--flights must be >= 1, got {flights}")
    air = DragConfig(enabled=True)
    p0, v0 = thesis_throw(0.2, 0.14)
    vacuum = plane_crossing(p0, v0)
    t, p = drag_plane_crossing(p0, v0, MASS, BALL_RADIUS, air, 0.35)
    print(
        f"the thesis's throw in air crosses the catch plane {1e3 * (t - vacuum.time):.1f} ms "
        f"later and {1e2 * (vacuum.p_WBall[2] - p[2]):.1f} cm lower than in a vacuum"
    )
    models = {"with drag": FlightModel(k=air.k(MASS, BALL_RADIUS)), "vacuum": FlightModel()}
    errors = {name: [] for name in models}
    for seed in range(20):
        times, z, _, _, _, p_cross = noisy_flight(p0, v0, MASS, BALL_RADIUS, air, seed)
        for name, model in models.items():
            _, p_pred, _ = predicted_crossing(track(times, z, 0.005, model)[-1], model, 0.35)
            errors[name].append(1e3 * np.linalg.norm(p_pred - p_cross))
    for name, e in errors.items():
        print(
            f"filter {name}: predicted crossing 0.3 s ahead off by median {np.median(e):.1f} "
            f"mm, 95th percentile {np.percentile(e, 95):.1f} mm (20 seeds)"
        )

    k = air.k(MASS, BALL_RADIUS)
    for q in (1e-4, 0.0):
        model, e = FlightModel(k=k, q=q), []
        for seed in range(flights):
            p0, v0 = thesis_throw(0.1 * (seed % 5), 0.07 * ((seed // 5) % 6))
            times, z, _, _, _, p_cross = noisy_flight(
                p0, v0, MASS, BALL_RADIUS, air, seed, lead_s=0.33
            )
            _, p_pred, _ = predicted_crossing(track(times, z, 0.005, model)[-1], model, 0.35)
            e.append(1e3 * np.linalg.norm(p_pred - p_cross))
        under = float(np.mean(np.array(e) < 10.0))
        stderr = math.sqrt(under * (1.0 - under) / flights)
        print(
            f"drag filter, process noise q = {q:g} m^2/s^3, from the measurements up to "
            f"0.33 s before the crossing ({flights} flights to the grid's points): median "
            f"{np.median(e):.1f} mm, 95th percentile {np.percentile(e, 95):.1f} mm, "
            f"{100 * under:.1f} % under 10 mm (standard error {100 * stderr:.1f} %)"
        )


if __name__ == "__main__":
    main()
