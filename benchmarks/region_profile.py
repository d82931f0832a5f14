"""Where a region map's time goes: the first --throws region throws (Camera, the catch point on
the path) run in this process under cProfile, with region_benchmark's A (the defaults before
issue 32) or B (today's) or a YAML of overrides; prints the total and the functions with the
most cumulative time. Profiling slows Python more than Drake's C++: compare A and B, not
wall times. Asserts nothing.

    python benchmarks/region_profile.py A|B|YAML [--throws 40] [--top 30]
"""

import argparse
import cProfile
import pstats

from pydrake.common.yaml import yaml_dump_typed
from region_benchmark import BEFORE, TODAY

from catchbot.batch.runner import run_one
from catchbot.region import region_throws
from catchbot.scenario import Scenario, load_scenario


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("which", help="A, B or YAML overrides of Camera")
    parser.add_argument("--throws", type=int, default=40)
    parser.add_argument("--top", type=int, default=30)
    args = parser.parse_args()
    overrides = {"A": BEFORE, "B": TODAY}.get(args.which, args.which)
    scenario = load_scenario("Camera", overrides=overrides)
    scenario_yaml = yaml_dump_typed(scenario, schema=Scenario)
    profile = cProfile.Profile()
    profile.enable()
    for item in region_throws(args.throws, seed=0):
        run_one(scenario_yaml, item)
    profile.disable()
    print(f"{args.throws} throws under {overrides}")
    pstats.Stats(profile).sort_stats("cumulative").print_stats(args.top)


if __name__ == "__main__":
    main()
