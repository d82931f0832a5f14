"""The command line's studies: convergence, sweep and camera-study, each one batch or several
of throws (catchbot.batch) in an output folder, as the batch commands (catchbot.cli_batch)."""

import json
import sys
from pathlib import Path

from catchbot.cli_batch import _add_batch_options, _batch_command, _check_workers, _out_folder
from catchbot.cli_common import (
    CAMERA_BOUNDS,
    EXIT_CAUGHT,
    EXIT_NOT_CAUGHT,
    UsageError,
    _add_scenario_options,
    _finite,
    _listed,
    _scenario,
    _throw_options,
)


@_batch_command
def cmd_convergence(args) -> int:
    from catchbot.batch import BatchError, grid_throws, throws_from_file
    from catchbot.convergence import CENTRE_AND_CORNERS, run_study
    from catchbot.scenario import MIN_TIME_STEP_S

    scenario = _scenario(args)
    _check_workers(args)
    if args.throws in ("centre-corners", "grid"):
        throws = grid_throws(speed=args.speed, elevation_deg=args.elevation)
        if args.throws == "centre-corners":
            throws = [t for t in throws if t.test in CENTRE_AND_CORNERS]
    else:
        try:
            throws = throws_from_file(Path(args.throws), args.speed, args.elevation)
        except ValueError as e:  # the file and the row named (a wrong suffix too)
            raise UsageError(
                f"--throws must be centre-corners, grid or a throws file, as grid's --throws: {e}"
            ) from None
    models = [args.contact] if args.contact else ["point", "hydroelastic"]
    if scenario.continuous:
        from catchbot.scenario import ACCURACY_RANGE

        accuracy = scenario.simulator_config.accuracy
        if accuracy / 16 < ACCURACY_RANGE[0]:
            raise UsageError(
                f"a sixteenth of the accuracy is {accuracy / 16:g}; the finest "
                f"allowed is {ACCURACY_RANGE[0]:g}"
            )
        what = (
            f"3 accuracies (CENIC at {accuracy:g}, a quarter of it, a sixteenth: about "
            f"half the steps each time)"
        )
    else:
        finest = scenario.plant.time_step / 4
        if finest < MIN_TIME_STEP_S:
            raise UsageError(
                f"a quarter of the step is {finest:g} s; the finest allowed is "
                f"{MIN_TIME_STEP_S:g} s"
            )
        what = f"3 steps ({scenario.plant.time_step:g} s, half, a quarter)"
    out = _out_folder(args)
    print(
        f"{len(throws)} throws x {len(models)} contact models x {what} into {args.out}/",
        file=sys.stderr,
    )
    try:
        study = run_study(
            scenario,
            throws,
            out,
            models,
            workers=args.workers,
            resume=args.resume,
            overwrite=args.overwrite,
        )
    except BatchError as e:
        raise UsageError(str(e)) from None
    print(study.table())
    print()
    print(study.torque_table())
    if study.has_throws():  # a scenario with a throw back: its landing error at each step
        print()
        print(study.throw_table())
    finest = "accuracy" if scenario.continuous else "step"
    print(
        f"\nconverged: {'yes' if study.converged() else 'no'} (verdicts equal at every "
        f"{finest}, position errors within {100 * study.tolerance:g} % or "
        f"{study.floor_mm:g} mm of the finest {finest}'s); caught or not at every {finest}: "
        f"{'the same' if study.outcome_converged() else 'differs'}; "
        f"{args.out}/convergence.md, convergence.json"
    )
    return EXIT_CAUGHT if study.converged() else EXIT_NOT_CAUGHT


@_batch_command
def cmd_sweep(args) -> int:
    from catchbot.batch import BatchError
    from catchbot.sweep import check_sweep, run_sweep

    scenario = _scenario(args)
    _check_workers(args)
    try:
        check_sweep(args.elevations, args.speeds)
    except ValueError as e:
        raise UsageError(str(e)) from None
    out = _out_folder(args)
    try:
        sweep = run_sweep(
            scenario,
            args.target,
            out,
            args.elevations,
            args.speeds,
            workers=args.workers,
            resume=args.resume,
            overwrite=args.overwrite,
        )
    except (BatchError, ValueError) as e:
        raise UsageError(str(e)) from None
    print(f"throws to ({args.target[0]:g}, {args.target[1]:g}) m on the catch plane:\n")
    print(sweep.table())
    lines = sweep.explanations()
    if lines:
        print("\nnot caught:")
        print("\n".join(f"- {line}" for line in lines))
    print(f"\n{sweep.caught()} / {len(sweep.rows)} caught; {out}/ (results.csv, sweep.md)")
    return EXIT_CAUGHT if sweep.caught() == len(sweep.rows) else EXIT_NOT_CAUGHT


@_batch_command
def cmd_camera_study(args) -> int:
    from catchbot.batch import BatchError, grid_throws
    from catchbot.camera_study import check_cells, run_study, seed_table, study_table
    from catchbot.metrics import finite_or_none

    scenario = _scenario(args)
    _check_workers(args)
    for option, values, flag in (
        ("--noises-mm", args.noises_mm, "--noise-mm"),
        ("--rates-hz", args.rates_hz, "--sensor-rate"),
    ):
        _, _, low, high, _ = CAMERA_BOUNDS[flag]
        if values and not all(low <= v <= high for v in values):
            raise UsageError(f"{option} must be in [{low:g}, {high:g}], got {_listed(values)}")
    if len(set(args.seeds)) != len(args.seeds):
        raise UsageError(f"--seeds repeats a seed: {' '.join(map(str, args.seeds))}")
    try:
        check_cells(scenario, args.out, args.seeds, args.noises_mm, args.rates_hz)
    except ValueError as e:
        raise UsageError(str(e)) from None
    out = _out_folder(args)
    try:
        cells = run_study(
            scenario,
            out,
            args.seeds,
            args.noises_mm,
            args.rates_hz,
            grid_throws(speed=args.speed, elevation_deg=args.elevation),
            workers=args.workers,
            resume=args.resume,
            progress=lambda text: print(text, file=sys.stderr),
            overwrite=args.overwrite,
        )
    except (BatchError, ValueError) as e:
        raise UsageError(str(e)) from None
    text = study_table(cells, args.seeds)
    if len(args.seeds) > 1:
        text += "".join(
            f"\n\nnoise {c.noise_mm:g} mm, {c.rate_hz:g} Hz, by seed:\n\n" + seed_table(c)
            for c in cells
        )
    (out / "study.md").write_text(text + "\n")
    summaries = finite_or_none([c.summary() for c in cells])  # strict JSON: null, not NaN
    (out / "study.json").write_text(json.dumps(summaries, indent=1, allow_nan=False) + "\n")
    print(text)
    print(f"\n{args.out}/ (study.md, study.json, a folder per noise, rate and seed)")
    return EXIT_CAUGHT if all(c.caught() == len(c.rows) for c in cells) else EXIT_NOT_CAUGHT


def add_convergence_parser(sub) -> None:
    p = sub.add_parser(
        "convergence",
        help="the same throws at the scenario's step, half and a "
        "quarter of it, both contact models: do the verdicts "
        "change?",
    )
    _throw_options(p)
    _add_scenario_options(p)
    p.add_argument(
        "--throws",
        default="centre-corners",
        metavar="centre-corners|grid|FILE",
        help="the thesis grid's centre and four corners (default), all 30, or the "
        "throws of a CSV or YAML file, as grid's --throws (a map's throws: "
        "columns test, px, py, pz, vx, vy, vz)",
    )
    _add_batch_options(p, "catchbot_out/convergence")
    p.set_defaults(func=cmd_convergence)


def add_sweep_parser(sub) -> None:
    from catchbot.sweep import DEFAULT_ELEVATIONS_DEG, DEFAULT_SPEEDS_M_S

    p = sub.add_parser(
        "sweep",
        help="throws at one catch point over speeds and elevations: "
        "a table of verdicts, and why each miss failed",
    )
    p.add_argument(
        "--target",
        nargs=2,
        type=_finite("--target"),
        metavar=("X", "H"),
        default=[0.2, 0.14],
        help="catch point on the plane (m, default the grid's centre 0.2 0.14)",
    )
    p.add_argument(
        "--elevations",
        nargs="+",
        type=_finite("--elevations"),
        metavar="DEG",
        default=list(DEFAULT_ELEVATIONS_DEG),
        help=f"throw elevations in deg (default {_listed(DEFAULT_ELEVATIONS_DEG)})",
    )
    p.add_argument(
        "--speeds",
        nargs="+",
        type=_finite("--speeds"),
        metavar="V",
        default=list(DEFAULT_SPEEDS_M_S),
        help=f"throw speeds in m/s (default {_listed(DEFAULT_SPEEDS_M_S)})",
    )
    _add_scenario_options(p)
    _add_batch_options(p, "catchbot_out/sweep")
    p.set_defaults(func=cmd_sweep)


def add_camera_study_parser(sub) -> None:
    p = sub.add_parser(
        "camera-study",
        help="the grid seen by a camera, for several seeds, "
        "noise levels and rates: catches and the filter's "
        "prediction errors",
    )
    p.add_argument(
        "--seeds",
        nargs="+",
        type=int,
        default=list(range(10)),
        metavar="N",
        help="random seeds, a grid each (default 0 to 9)",
    )
    p.add_argument(
        "--noises-mm",
        nargs="+",
        type=_finite("--noises-mm"),
        metavar="SIGMA",
        help="camera noise levels per axis, mm (default the scenario's; the "
        "issue's table: 0 2 5 10)",
    )
    p.add_argument(
        "--rates-hz",
        nargs="+",
        type=_finite("--rates-hz"),
        metavar="HZ",
        help="camera rates, Hz (default the scenario's; the table: 50 100 200)",
    )
    _throw_options(p)
    _add_scenario_options(p)
    p.set_defaults(scenario="Camera")
    _add_batch_options(p, "catchbot_out/camera_study")
    p.set_defaults(func=cmd_camera_study)


@_batch_command
def cmd_throw_study(args) -> int:
    from catchbot.throw_study import run_throw_study, write_throw_study

    scenario = _scenario(args)
    _check_workers(args)
    if not all(0.5 <= d <= 8.0 for d in args.distances):
        raise UsageError(f"--distances must be in [0.5, 8] m, got {_listed(args.distances)}")
    if not all(-1.0 <= h <= 1.5 for h in args.heights):
        raise UsageError(f"--heights must be in [-1, 1.5] m, got {_listed(args.heights)}")
    out = _out_folder(args)
    rows = run_throw_study(
        scenario,
        out,
        args.distances,
        args.heights,
        workers=args.workers,
        resume=args.resume,
        overwrite=args.overwrite,
    )
    print(write_throw_study(rows, out))
    print(f"\nresults in {out}/ (results.csv, throw_study.csv, throw_study.md, throw_study.png)")
    return EXIT_CAUGHT if all(r["verdict"] == "thrown" for r in rows) else EXIT_NOT_CAUGHT


def add_throw_study_parser(sub) -> None:
    from catchbot.throw_study import DEFAULT_DISTANCES_M, DEFAULT_HEIGHTS_M

    p = sub.add_parser(
        "throw-study",
        help="the grid's centre throw caught and thrown back to targets over distance and "
        "height: a table and a figure of the landing error",
    )
    p.add_argument(
        "--distances",
        nargs="+",
        type=_finite("--distances"),
        metavar="M",
        default=list(DEFAULT_DISTANCES_M),
        help="target distances in front of the shoulder, m (default "
        f"{_listed(DEFAULT_DISTANCES_M)})",
    )
    p.add_argument(
        "--heights",
        nargs="+",
        type=_finite("--heights"),
        metavar="M",
        default=list(DEFAULT_HEIGHTS_M),
        help=f"target heights z_W, m (default {_listed(DEFAULT_HEIGHTS_M)}: hip, shoulder, "
        "above the head)",
    )
    _add_scenario_options(p)
    _add_batch_options(p, "catchbot_out/throw_study")
    p.set_defaults(func=cmd_throw_study)


def cmd_rally(args) -> int:
    from pydrake.common.yaml import yaml_dump_typed

    from catchbot.batch import write_atomically
    from catchbot.rally import format_rally, rally_record, resumed_cycles, run_rally
    from catchbot.scenario import Scenario

    scenario = _scenario(args)
    if not 1 <= args.cycles <= 1000:
        raise UsageError(f"--cycles must be in [1, 1000], got {args.cycles}")
    if not 1.0 <= args.speed <= 15.0:
        raise UsageError(f"--speed must be in [1, 15] m/s, got {args.speed:g}")
    if not 0.0 <= args.spread < args.speed:
        raise UsageError(f"--spread must be in [0, --speed) m/s, got {args.spread:g}")
    if args.resume and not args.out:
        raise UsageError("--resume needs --out (the folder whose rally.json to go on with)")
    # --seed (the scenario's random_seed, validated with it) seeds the partner's draws too.
    seed = scenario.random_seed
    scenario_yaml = yaml_dump_typed(scenario, schema=Scenario)
    save, done = None, []
    if args.out:  # checked, locked and refused if it holds a rally, before any cycle runs
        out = _out_folder(args)
        saved = out / "rally.json"
        if args.resume and saved.exists():
            try:
                record = json.loads(saved.read_text())
                done = resumed_cycles(record, seed, args.speed, args.spread, scenario_yaml)
            except (ValueError, AttributeError) as e:
                raise UsageError(f"cannot resume the rally in {out}: {e}") from None
            if len(done) > args.cycles:
                raise UsageError(
                    f"cannot resume the rally in {out}: it has {len(done)} cycles, more than "
                    f"--cycles {args.cycles} (nothing is cut from it)"
                )
        elif saved.exists() and not args.overwrite:
            raise UsageError(
                f"the output folder {out} already holds a rally (rally.json); give --resume "
                "to go on with it, --overwrite to replace it, or another --out"
            )

        def save(cycles):  # after every cycle: a run stopped part-way keeps those done
            record = rally_record(seed, args.speed, cycles, args.spread, scenario_yaml)
            write_atomically(saved, json.dumps(record, indent=2) + "\n")

    cycles = run_rally(
        scenario, args.cycles, seed, args.speed, args.spread, on_cycle=save, done=done
    )
    print(format_rally(cycles))
    if args.out:
        print(f"\nresults in {args.out}/rally.json")
    return EXIT_CAUGHT if all(c.kept_up for c in cycles) else EXIT_NOT_CAUGHT


def add_rally_parser(sub) -> None:
    p = sub.add_parser(
        "rally",
        help="a partner throws, the arm catches and throws back, the partner's next throw "
        "starts where the last came down: every cycle's verdict and the longest run",
    )
    p.add_argument("--cycles", type=int, default=20, help="how many cycles (default 20)")
    p.add_argument(
        "--speed", type=_finite("--speed"), default=5.2, help="the partner's speed (m/s, 5.2)"
    )
    p.add_argument(
        "--spread",
        type=_finite("--spread"),
        default=0.2,
        help="the partner's speed is uniform within this of --speed (m/s, 0.2)",
    )
    p.add_argument(
        "--out", help="write rally.json to this folder, cycle by cycle (one run at a time)"
    )
    again = p.add_mutually_exclusive_group()
    again.add_argument(
        "--resume",
        action="store_true",
        help="go on with the rally in --out (the same seed, speed, spread and scenario): run "
        "only the cycles it does not have, as they would have run",
    )
    again.add_argument(
        "--overwrite", action="store_true", help="replace the rally.json already in --out"
    )
    _add_scenario_options(p)
    p.set_defaults(func=cmd_rally)
