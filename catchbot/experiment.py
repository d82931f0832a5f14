"""One catch, end to end: the throw, the diagram (built once per scenario), the simulation
and when it ends. :func:`run_catch` returns a catchbot.measurement.CatchRun: what the run
measured and the verdict."""

import dataclasses
import math
import time

import numpy as np
from pydrake.common.yaml import yaml_dump_typed
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from catchbot.arm_model import load_bin_geometry
from catchbot.ballistics import (
    CATCH_PLANE_Y,
    BallFlightError,
    check_state,
    plane_crossing,
    thesis_throw,
)
from catchbot.contact import BALL_RADIUS
from catchbot.diagram import CatchDiagram, build_catch_diagram
from catchbot.kinematics import JOINT_NAMES, Q_HOME, R_W_T, forward_kinematics
from catchbot.measurement import CatchRun, measure
from catchbot.scenario import Scenario
from catchbot.scene import build_held_scene


@dataclasses.dataclass
class Throw:
    """The ball's initial state in W (m, m/s), and the thesis target it came from, if any."""

    p_WBall: list[float]
    v_WBall: list[float]
    target: list[float] | None = None  # (x, h) on the catch plane
    # m, W: where a scenario that throws back aims this throw (None: throw_target's rule).
    throw_to: list[float] | None = None

    @staticmethod
    def at_target(
        x: float, h: float, speed: float = 5.2, elevation_deg: float = 45.0, plane_y: float = 0.35
    ) -> "Throw":
        p, v = thesis_throw(x, h, speed, elevation_deg, plane_y)
        return Throw(p.tolist(), v.tolist(), [x, h])

    def validate(self, scenario: Scenario) -> None:
        """BallFlightError (a ValueError) when the ball cannot be caught on the plane."""
        check_state(self.p_WBall, self.v_WBall)
        plane_crossing(self.p_WBall, self.v_WBall, floor_z=scenario.floor_z)
        if self.throw_to is not None:  # checked as the scenario's own target is
            dataclasses.replace(scenario.throw, target_m=list(self.throw_to)).validate()


def duration_for(scenario: Scenario, t_catch: float | None) -> float:
    """The longest a run may be simulated: the thesis's 2.2 s at least, and settle_time_s after
    the release for the ball to fall and settle in the bin. A run ends earlier once its outcome
    is decided (:class:`OutcomeMonitor`). For a continuous plant it ends on a control event's
    time (Drake computes them as k * period): an end a hair past one would be a sliver step,
    which Drake 1.51.1's CENIC fails on (Scenario._validate_continuous)."""
    duration = scenario.min_duration_s
    if t_catch is not None:
        duration = max(duration, scenario.phases(t_catch).release + scenario.settle_time_s)
        if scenario.throw.enabled:  # and for the thrown ball to come down
            release = scenario.phases(t_catch).throw.release
            duration = max(duration, release + scenario.throw.flight_allowance_s)
    if scenario.continuous:
        period = scenario.control_period_s
        duration = math.ceil(duration / period - 1e-9) * period
    return duration


def throw_target(scenario: Scenario, throw: Throw) -> list[float]:
    """m, W: where a throw back aims: the throw's own throw_to, the scenario's throw.target_m,
    or the point the ball was launched from."""
    if throw.throw_to is not None:
        return list(map(float, throw.throw_to))
    return list(scenario.throw.target_m) or list(map(float, throw.p_WBall))


def new_simulator(diagram, scenario: Scenario, context=None):
    """A Drake Simulator of `diagram` (a catch diagram or a held scene of `scenario`) under the
    scenario's integrator: its simulator_config (CENIC) for a continuous plant; a discrete
    plant has no continuous state to integrate."""
    simulator = Simulator(diagram, context) if context is not None else Simulator(diagram)
    if scenario.continuous:
        ApplySimulatorConfig(scenario.simulator_config, simulator)
    return simulator


def frame_camera(meshcat, throw: "Throw", bin_position) -> None:
    """Point Meshcat's camera at the arm and the ball's path (its default view is from so far
    that the arm is a speck): from the side and above, looking at a point between the shoulder,
    the bin and the last metre of the throw before the catch plane, from about 2.3 m (checked in
    headless Chromium)."""
    p0 = np.asarray(throw.p_WBall, dtype=float)
    crossing = plane_crossing(p0, throw.v_WBall).p_WBall
    toward = (p0 - crossing) / max(float(np.linalg.norm(p0 - crossing)), 1e-9)
    points = np.array([np.zeros(3), np.asarray(bin_position, dtype=float), crossing + toward])
    target = points.mean(axis=0)
    meshcat.SetCameraPose(target + np.array([1.9, 0.9, 0.9]), target)


class OutcomeMonitor:
    """A Simulator monitor that ends a run once its outcome can no longer change.

    Not before `earliest` (s: the release, or the thesis's 2.2 s when later), decided when the
    ball has been trapped in the bin (inside its walls, with too little energy to climb over
    the rim: the bin is fixed and contact only takes energy away) for `dwell` seconds, or has
    been at rest (under `rest_speed`) for `dwell` seconds anywhere. At any time, decided when
    the ball lies on the room's floor (below the bin's floor and out of the arm's reach: it
    was not held to the release, or it missed the bin, and no later motion can change that)
    or when `unreachable(root_context, p_WBall)` says the arm will never follow a plan (the
    catch is unreachable, whatever the ball does next). With stop false it only records when
    (decided_at) and lets the run go on."""

    def __init__(
        self,
        plant,
        ball,
        bin_geometry,
        floor_z: float,
        earliest: float,
        dwell: float = 0.1,
        rest_speed: float = 0.01,
        unreachable=None,
        stop: bool = True,
    ):
        self._stop = stop
        self._plant, self._bin, self._floor_z = plant, bin_geometry, floor_z
        self._unreachable = unreachable
        self._ball = ball
        self._earliest, self._dwell, self._rest_speed = earliest, dwell, rest_speed
        self._trapped_since = self._rest_since = None
        self.decided_at: float | None = None  # s, when the outcome was decided

    def __call__(self, root_context):

        if self.decided_at is not None:  # (only when not stopping: a run that stops has ended)
            return EventStatus.DidNothing()
        status = self._decide(root_context)
        return status if self._stop else EventStatus.DidNothing()

    def _decide(self, root_context):

        t = root_context.get_time()
        context = self._plant.GetMyContextFromRoot(root_context)
        # The ball's free joint's state, [q_WB (4), p_WB, w_WB, v_WB], all in W: its pose and
        # velocity without the plant's kinematics (the same numbers to the bit,
        # tests/test_verdicts.py).
        x = self._plant.GetPositionsAndVelocities(context, self._ball)
        p, v = x[4:7], x[10:13]
        trapped = self._bin.contains(p, v)
        resting = math.sqrt(float(v.dot(v))) < self._rest_speed  # (np.linalg.norm's own sum)
        self._trapped_since = (
            (self._trapped_since if self._trapped_since is not None else t) if trapped else None
        )
        self._rest_since = (
            (self._rest_since if self._rest_since is not None else t) if resting else None
        )
        if self._unreachable is not None and self._unreachable(root_context, p):
            self.decided_at = t
            return EventStatus.ReachedTermination(None, "the catch is unreachable")
        if p[2] - BALL_RADIUS <= self._floor_z + 0.002:
            # (Before the thesis's 2.2 s too: a missed or dropped ball reaches the floor at
            # about 1 s; run on to 2.2 s, a map's missed and dropped throws took about twice
            # the time.)
            self.decided_at = t
            return EventStatus.ReachedTermination(None, "the ball is on the floor")
        if t < self._earliest:
            return EventStatus.DidNothing()
        if any(
            since is not None and t - since >= self._dwell
            for since in (self._trapped_since, self._rest_since)
        ):
            self.decided_at = t
            return EventStatus.ReachedTermination(None, "the outcome is decided")
        return EventStatus.DidNothing()


_DIAGRAMS: dict[str, CatchDiagram] = {}


def cached_catch_diagram(scenario: Scenario) -> CatchDiagram:
    """The catch diagram of the scenario, built once per process for each scenario (its
    random_seed aside: a camera's seed is set in each run's context): a batch worker builds its
    diagram once, not once a throw (0.4 s of a 3 s throw). The last two scenarios are kept."""
    key = yaml_dump_typed(dataclasses.replace(scenario, random_seed=0), schema=Scenario)
    if key not in _DIAGRAMS:
        while len(_DIAGRAMS) >= 2:
            _DIAGRAMS.pop(next(iter(_DIAGRAMS)))
        _DIAGRAMS[key] = build_catch_diagram(scenario)
    return _DIAGRAMS[key]


def _unreachable_test(built: CatchDiagram, scenario: Scenario):
    """unreachable(root_context, p_WBall) for the OutcomeMonitor: the arm follows no plan and
    never will. With the thesis's single exact measurement, once its plan has failed; with a
    camera, which may still predict a reachable catch, once the ball is past the catch plane."""
    source = built.trajectory_source
    exact = scenario.sensing.mode == "exact"
    followed = False  # once the arm follows a plan it always will (a failed re-plan keeps it)

    def unreachable(root_context, p_WBall) -> bool:
        nonlocal followed
        if followed:
            return False
        record = source.record(source.GetMyContextFromRoot(root_context))
        if record.following:
            followed = True
            return False
        if exact:
            return record.plan is not None
        return p_WBall[1] < CATCH_PLANE_Y - BALL_RADIUS

    return unreachable


def throw_seed(random_seed: int, throw: Throw) -> int:
    """The seed of one throw's random draws: from the scenario's random_seed and the throw's
    start (so the throws of a batch do not share their noise, and a run repeats exactly)."""
    words = np.frombuffer(
        np.asarray([*throw.p_WBall, *throw.v_WBall], dtype=np.float64).tobytes(), dtype=np.uint32
    )
    return int(np.random.SeedSequence([int(random_seed), *words.tolist()]).generate_state(1)[0])


def scenario_for_throw(scenario: Scenario, throw: Throw) -> Scenario:
    """The scenario one throw runs under: a camera scenario's random_seed is the throw's own
    (throw_seed), so that each throw has its own draws; any other scenario as it is."""
    if scenario.sensing.mode != "camera":
        return scenario
    return dataclasses.replace(scenario, random_seed=throw_seed(scenario.random_seed, throw))


def run_catch(
    scenario: Scenario,
    throw: Throw,
    meshcat=None,
    html: str | None = None,
    after_each_step=None,
    run_to_end: bool = False,
) -> CatchRun:
    """Simulate one throw. Raises BallFlightError (a ValueError) for a throw that never
    reaches the catch plane; every other outcome is a verdict. after_each_step and
    run_to_end: as simulate_catch's (cached_catch_diagram(scenario_for_throw(scenario,
    throw)) is the diagram it runs)."""
    scenario.validate()
    throw.validate(scenario)
    scenario = scenario_for_throw(scenario, throw)
    start = time.perf_counter()
    built = (
        cached_catch_diagram(scenario)
        if meshcat is None
        else build_catch_diagram(scenario, meshcat=meshcat)
    )
    return simulate_catch(
        built,
        scenario,
        throw,
        meshcat,
        html,
        start=start,
        after_each_step=after_each_step,
        run_to_end=run_to_end,
    )


def simulate_catch(
    built: CatchDiagram,
    scenario: Scenario,
    throw: Throw,
    meshcat=None,
    html: str | None = None,
    start: float | None = None,
    after_each_step=None,
    run_to_end: bool = False,
) -> CatchRun:
    """Simulate throw on a built catch diagram of scenario (run_catch's recipe, without its
    checks and its diagram cache): a fresh context, the outcome monitor, the simulation (under
    the scenario's simulator_config for a continuous plant), the measurements. start: the
    perf_counter the wall time counts from; after_each_step: called with the root context
    after each integrator step (benchmarks/catch_benchmark.py records the plant's commands);
    run_to_end: simulate to duration_for's bound even once the outcome is decided (for
    figures of the whole run; the result's outcome_decided_s still says when it was)."""
    start = time.perf_counter() if start is None else start
    crossing = plane_crossing(throw.p_WBall, throw.v_WBall, floor_z=scenario.floor_z)
    context = built.new_context(scenario.random_seed)
    simulator = new_simulator(built.diagram, scenario, context)
    built.set_initial_state(context, throw.p_WBall, throw.v_WBall)
    if scenario.throw.enabled:
        built.set_throw_target(context, throw_target(scenario, throw))
    duration = duration_for(scenario, crossing.time)
    monitor = OutcomeMonitor(
        built.plant,
        built.ball,
        load_bin_geometry(scenario.bin_position),
        scenario.floor_z,
        max(scenario.min_duration_s, scenario.phases(crossing.time).open),
        unreachable=_unreachable_test(built, scenario),
        stop=not run_to_end,
    )

    def at_each_step(root_context):
        after_each_step(root_context)
        return monitor(root_context)

    simulator.set_monitor(at_each_step if after_each_step is not None else monitor)
    if meshcat is not None:
        frame_camera(meshcat, throw, scenario.bin_position)
    if meshcat is not None and html:
        meshcat.StartRecording(set_visualizations_while_recording=False)
    simulator.Initialize()
    built.advance_to(simulator, duration)  # (and the drag's damping, once a control period)
    duration = context.get_time()  # earlier than the bound when the outcome was decided
    if meshcat is not None and html:
        meshcat.StopRecording()
        meshcat.PublishRecording()
        with open(html, "w") as f:
            f.write(meshcat.StaticHtml())
    wall = time.perf_counter() - start
    return measure(built, context, scenario, throw, duration, wall, monitor.decided_at)


def measure_palm_restitution(
    scenario: Scenario, speed: float = 5.0, duration: float = 0.06
) -> float:
    """The ball's coefficient of restitution against the palm: the arm at its home pose (palm
    up) with its joints locked, so that the number is the ball's and the palm's and not the
    PD-held arm's give; gravity off; the ball thrown at `speed` (m/s) along the palm normal from
    10 mm above its resting place. Returns v_out / v_in along the normal."""

    if scenario.continuous:  # (Drake 1.51.1's CENIC cannot lock joints)
        raise ValueError(
            "measure_palm_restitution needs a discrete plant; for a continuous "
            "one use catchbot.bounce"
        )
    held = build_held_scene(scenario)
    plant = held.scene.plant
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    for name in JOINT_NAMES:
        plant.GetJointByName(name, held.scene.arm).Lock(held.plant_context)
    # The palm frame's origin is where a resting ball's centre is; it faces +z_W at home.
    p_rest = R_W_T @ forward_kinematics(Q_HOME)[:3, 3]
    held.set_ball(p_rest + [0.0, 0.0, 0.01], [0.0, 0.0, -speed])
    ball = plant.GetBodyByName("ball", held.scene.ball)
    simulator = Simulator(held.diagram, held.context)
    simulator.Initialize()
    v_out = -speed
    step = scenario.plant.time_step
    for k in range(1, int(round(duration / step)) + 1):
        simulator.AdvanceTo(k * step)
        v = plant.EvalBodySpatialVelocityInWorld(held.plant_context, ball).translational()[2]
        v_out = max(v_out, v)
    return v_out / speed


__all__ = [
    "BallFlightError",
    "CatchRun",
    "Throw",
    "measure_palm_restitution",
    "new_simulator",
    "run_catch",
]
