"""Benchmark one catch: wall time, real-time factor, and the ratio to the same plant stepped
alone (its PD holding the home pose, the same ball thrown) for the same simulated time, measured
in the same run. Prints figures; asserts nothing (these machines are shared and noisy).

    python benchmarks/catch_benchmark.py [--contact hydroelastic point] [--repeat 3] [--profile]
"""

import argparse
import cProfile
import io
import pstats
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from catchbot.ballistics import plane_crossing
from catchbot.diagram import add_scene, set_hand
from catchbot.experiment import Throw, duration_for, run_catch
from catchbot.kinematics import JOINT_NAMES, Q_HOME, IkConfig
from catchbot.planning import plan_catch
from catchbot.scenario import load_scenario


def plant_alone(scenario, throw, duration):
    """Wall time (s) of the scene's plant stepped alone for `duration` simulated seconds."""
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    plant = scene.plant
    names = [plant.get_joint_actuator(i).joint().name()
             for i in plant.GetJointActuatorIndices(scene.arm)]
    q_d = dict(zip(JOINT_NAMES, Q_HOME))
    q_d.update({d.joint: d.open_rad for d in scene.digits})
    desired = np.concatenate([[q_d[n] for n in names], np.zeros(len(names))])
    source = builder.AddSystem(ConstantVectorSource(desired))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(scene.arm))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    for name, q in zip(JOINT_NAMES, Q_HOME):
        plant.GetJointByName(name, scene.arm).set_angle(plant_context, q)
    set_hand(plant, plant_context, scene.arm, scene.digits, closed=False)
    from pydrake.math import RigidTransform
    from pydrake.multibody.math import SpatialVelocity

    ball = plant.GetBodyByName("ball", scene.ball)
    plant.SetFreeBodyPose(plant_context, ball, RigidTransform(np.asarray(throw.p_WBall)))
    plant.SetFreeBodySpatialVelocity(plant_context, ball,
                                     SpatialVelocity(np.zeros(3), np.asarray(throw.v_WBall)))
    start = time.perf_counter()
    simulator.Initialize()
    simulator.AdvanceTo(duration)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--contact", nargs="+", default=["hydroelastic", "point"])
    parser.add_argument("--target", nargs=2, type=float, default=[0.2, 0.14])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each; the best counts")
    parser.add_argument("--profile", action="store_true", help="cProfile one catch")
    args = parser.parse_args()
    throw = Throw.at_target(*args.target)

    print(f"throw at target {args.target}; best of {args.repeat} runs each")
    print(f"{'contact':13s} {'sim s':>6s} {'catch wall s':>12s} {'RTF':>5s} "
          f"{'plant alone s':>13s} {'RTF':>5s} {'ratio':>6s}  verdict")
    for contact in args.contact:
        scenario = load_scenario()
        scenario.contact.model = contact
        duration = duration_for(scenario, plane_crossing(throw.p_WBall, throw.v_WBall).time)
        catch_wall, verdict = [], None
        for _ in range(args.repeat):
            result = run_catch(scenario, throw).result
            catch_wall.append(result.wall_time_s)
            verdict = result.verdict
        alone = min(plant_alone(scenario, throw, duration) for _ in range(args.repeat))
        best = min(catch_wall)
        print(f"{contact:13s} {duration:6.2f} {best:12.2f} {duration / best:5.2f} "
              f"{alone:13.2f} {duration / alone:5.2f} {best / alone:6.2f}  {verdict}")

    scenario = load_scenario()
    c = plane_crossing(throw.p_WBall, throw.v_WBall)
    for method in ("robust", "thesis"):
        start = time.perf_counter()
        plan = plan_catch(Q_HOME, 0.0, c.time, c.p_WBall, c.v_WBall, scenario.plan,
                          IkConfig(method=method))
        wall = time.perf_counter() - start
        moving = plan.joints.iterations[plan.joints.iterations > 0]
        print(f"plan with IK at 1 kHz ({method}): {wall:.2f} s for {len(plan.joints.times)} "
              f"steps, {moving.mean():.2f} iterations per moving step")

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
