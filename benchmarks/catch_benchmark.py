"""Benchmark one catch: wall time, real-time factor, and the ratio to the same plant stepped
alone (its PD holding the home pose, the same ball thrown) for the time the catch simulated
(until its outcome was decided), measured in the same run. Prints figures; asserts nothing
(these machines are shared and noisy).

    python benchmarks/catch_benchmark.py [--contact hydroelastic point] [--scenarios Defaults
        Discrete] [--repeat 3] [--profile] [--bones]

For a continuous plant (the defaults) the plant alone runs under the same integrator, and the
last column is each scenario's catch against the first scenario's with the same contact model.
Then the same plant replaying the catch: the plant's desired-state input as the catch fed it
(sampled at each of the catch's steps) played back by a TrajectorySource, the same ball thrown,
so that it makes the same reach, impact and carry without the planner, the grasp, the monitor
or the logs: the catch's cost against that is what the diagram's own systems add. Then the
plant alone with and without a zero force wired to its applied-force input (the camera's air
drag comes in there: benchmarks/camera_benchmark.py), and the thesis's plan. --bones: the
catch with and without the digits' bones.
"""

import argparse
import cProfile
import io
import pstats
import time

import numpy as np
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource, ZeroOrderHold
from pydrake.trajectories import PiecewisePolynomial

from catchbot.arm_model import set_ball, set_hand
from catchbot.ballistics import plane_crossing
from catchbot.diagram import build_catch_diagram
from catchbot.experiment import Throw, new_simulator, run_catch, simulate_catch
from catchbot.kinematics import JOINT_NAMES, Q_HOME, WIDE_JOINT_LIMITS, IkConfig
from catchbot.planning import plan_catch, thesis_plan
from catchbot.prediction import PredictedCatch
from catchbot.scenario import load_scenario
from catchbot.scene import add_scene, build_held_scene


def plant_alone(scenario, throw, duration, zero_force=False):
    """(wall time (s), steps) of the scene's plant stepped alone for `duration` simulated
    seconds: its PD holding the home pose, the same ball thrown, no planning, no logging;
    zero_force: with its applied-force input wired to a zero force on the ball."""
    held = build_held_scene(scenario, zero_force=zero_force)
    held.set_ball(throw.p_WBall, throw.v_WBall)
    simulator = new_simulator(held.diagram, scenario, held.context)
    start = time.perf_counter()
    simulator.Initialize()
    simulator.AdvanceTo(duration)
    return time.perf_counter() - start, simulator.get_num_steps_taken()


def recorded_commands(scenario, throw):
    """(times (s), the arm instance's desired-state input at them) of one catch: the input
    read at the end of each of its integrator steps."""
    built = build_catch_diagram(scenario)
    plant, arm = built.plant, built.arm
    times, values = [], []

    def record(root_context):
        plant_context = plant.GetMyContextFromRoot(root_context)
        times.append(root_context.get_time())
        values.append(plant.get_desired_state_input_port(arm).Eval(plant_context))

    simulate_catch(built, scenario, throw, after_each_step=record)
    times, keep = np.unique(np.asarray(times), return_index=True)
    return times, np.asarray(values)[keep].T


def plant_replaying(scenario, throw, times, commands):
    """(wall time (s), steps, the ball's final position (m, W)) of the scene's plant fed the
    recorded desired-state commands (interpolated between the samples, held over each control
    period), the same ball thrown, nothing else in the diagram."""
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    source = builder.AddNamedSystem(
        "replay", TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, commands))
    )
    # Held over each control period, as the catch's systems update it: CENIC's steps then end
    # on the same events (without them, Drake 1.51.1's CENIC failed on this replay).
    hold = builder.AddNamedSystem(
        "hold", ZeroOrderHold(scenario.control_period_s, commands.shape[0])
    )
    builder.Connect(source.get_output_port(), hold.get_input_port())
    builder.Connect(hold.get_output_port(), scene.plant.get_desired_state_input_port(scene.arm))
    if scene.has_waist:  # held at 0, as the catch commands it where it is not turned
        waist = builder.AddNamedSystem("waist", ConstantVectorSource(np.zeros(2)))
        builder.Connect(waist.get_output_port(), scene.port("body.desired_state"))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = scene.plant.GetMyMutableContextFromRoot(context)
    for name, q in zip(JOINT_NAMES, Q_HOME):  # the catch's start (CatchDiagram's)
        scene.plant.GetJointByName(name, scene.arm).set_angle(plant_context, q)
    set_hand(scene.plant, plant_context, scene.arm, scene.digits, closed=False)
    set_ball(scene.plant, plant_context, scene.ball, throw.p_WBall, throw.v_WBall)
    simulator = new_simulator(diagram, scenario, context)
    simulator.set_monitor(lambda c: EventStatus.Succeeded())  # as the catch has one
    start = time.perf_counter()
    simulator.Initialize()
    simulator.AdvanceTo(times[-1])
    wall = time.perf_counter() - start
    ball = scene.plant.GetBodyByName("ball", scene.ball)
    p_end = scene.plant.EvalBodyPoseInWorld(plant_context, ball).translation()
    return wall, simulator.get_num_steps_taken(), np.asarray(p_end)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--contact", nargs="+", default=["hydroelastic", "point"])
    parser.add_argument("--scenarios", nargs="+", default=["Defaults", "Discrete"])
    parser.add_argument("--target", nargs=2, type=float, default=[0.2, 0.14])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each; the best counts")
    parser.add_argument("--profile", action="store_true", help="cProfile one catch")
    parser.add_argument(
        "--bones",
        action="store_true",
        help="also the catch without the digits' bones (contact.digit_bones "
        "false), interleaved with it, for each contact model",
    )
    args = parser.parse_args()
    throw = Throw.at_target(*args.target)

    print(f"throw at target {args.target}; best of {args.repeat} runs each")
    print(
        f"{'scenario':9s} {'contact':13s} {'sim s':>6s} {'catch wall s':>12s} {'RTF':>5s} "
        f"{'plant alone s':>13s} {'RTF':>5s} {'ratio':>6s} {'vs first':>8s}  verdict"
    )
    first, catches = {}, {}
    for name in args.scenarios:
        for contact in args.contact:
            scenario = load_scenario(name)
            scenario.contact.model = contact
            catch_wall, verdict, duration = [], None, None
            for _ in range(args.repeat):
                result = run_catch(scenario, throw).result
                catch_wall.append(result.wall_time_s)
                verdict = result.verdict
                duration = result.sim_time_s  # (a run ends when its outcome is decided)
            catches[name, contact] = (min(catch_wall), result.ball_final_position_m)
            alone = min(plant_alone(scenario, throw, duration)[0] for _ in range(args.repeat))
            best = min(catch_wall)
            first.setdefault(contact, best)
            print(
                f"{name:9s} {contact:13s} {duration:6.2f} {best:12.2f} {duration / best:5.2f} "
                f"{alone:13.2f} {duration / alone:5.2f} {best / alone:6.2f} "
                f"{best / first[contact]:8.2f}  {verdict}"
            )

    # The same plant making the same motion: the catch's commands replayed, nothing else.
    for name in args.scenarios:
        scenario = load_scenario(name)
        scenario.contact.model = args.contact[-1]
        times, commands = recorded_commands(scenario, throw)
        replays = [plant_replaying(scenario, throw, times, commands) for _ in range(args.repeat)]
        wall, steps, p_end = min(replays, key=lambda r: r[0])
        best, p_catch = catches[name, scenario.contact.model]  # the table's runs above
        apart = 1e3 * np.linalg.norm(p_end - p_catch)
        print(
            f"{name} ({scenario.contact.model}): the plant replaying the catch's commands for "
            f"{times[-1]:.2f} s: {wall:.2f} s, {steps} steps (the catch's: {len(times) - 1}), "
            f"the ball ending {apart:.1f} mm from where the catch left it; the catch "
            f"{best:.2f} s, {best / wall:.2f} times the replay"
        )

    # What the digits' bones cost: the catch with and without them, runs interleaved.
    if args.bones:
        for contact in args.contact:
            scenarios = {}
            for bones in (True, False):
                scenarios[bones] = load_scenario(args.scenarios[0])
                scenarios[bones].contact.model = contact
                scenarios[bones].contact.digit_bones = bones
                run_catch(scenarios[bones], throw)  # (its diagram built once)
            walls, results = {True: [], False: []}, {}
            for _ in range(args.repeat):
                for bones, scenario in scenarios.items():
                    results[bones] = run_catch(scenario, throw).result
                    walls[bones].append(results[bones].wall_time_s)
            same = all(
                results[True].to_dict()[k] == results[False].to_dict()[k]
                for k in ("verdict", "max_position_error_mm")
            )
            print(
                f"{args.scenarios[0]} ({contact}): the catch with the digits' bones "
                f"{min(walls[True]):.2f} s, without them {min(walls[False]):.2f} s "
                f"({min(walls[True]) / min(walls[False]):.2f} times); verdict and max "
                f"position error {'the same' if same else 'differ'}"
            )

    # What a wired applied-force input costs (the camera's air drag is one): the plant alone,
    # with and without a zero force on the ball, runs interleaved.
    scenario = load_scenario()
    runs = {False: [], True: []}
    for _ in range(args.repeat):
        for wired in runs:
            runs[wired].append(plant_alone(scenario, throw, 2.4, zero_force=wired))
    (bare, steps), (wired, wired_steps) = min(runs[False]), min(runs[True])
    print(
        f"the plant alone, 2.4 s (Defaults, point): {bare:.2f} s, {steps} steps; with a zero "
        f"force wired to its applied-force input {wired:.2f} s, {wired_steps} steps "
        f"({wired / bare:.2f} times)"
    )

    # The thesis's task-space plan: an IK solve at every control step (the defaults' joint-space
    # plan has none; benchmarks/plan_benchmark.py times both plans).
    c = plane_crossing(throw.p_WBall, throw.v_WBall)
    for method in ("robust", "thesis"):
        start = time.perf_counter()
        plan = plan_catch(
            Q_HOME,
            0.0,
            PredictedCatch.from_crossing(c),
            thesis_plan(),
            IkConfig(method=method),
            limits=WIDE_JOINT_LIMITS,
        )
        wall = time.perf_counter() - start
        moving = plan.joints.iterations[plan.joints.iterations > 0]
        print(
            f"the thesis's task-space plan, IK at 1 kHz ({method}): {wall:.2f} s for "
            f"{len(plan.joints.times)} steps, {moving.mean():.2f} iterations per moving step"
        )

    if args.profile:
        scenario = load_scenario()
        profiler = cProfile.Profile()
        profiler.enable()
        run_catch(scenario, throw)
        profiler.disable()
        out = io.StringIO()
        pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(12)
        print(out.getvalue())


if __name__ == "__main__":
    main()
