"""The command line's batch commands: grid, region, sweep, camera-study and convergence, each
a batch (or several) of throws in an output folder (catchbot.batch)."""

import argparse
import functools
import json
import sys
from pathlib import Path

from catchbot.cli_common import (
    CAMERA_BOUNDS,
    EXIT_CAUGHT,
    EXIT_NOT_CAUGHT,
    RunFailed,
    UsageError,
    _add_scenario_options,
    _finite,
    _listed,
    _path,
    _scenario,
    _throw_options,
)


def _batch_command(func):
    """A batch command whose batch errors are the command line's: a BatchError (nothing ran)
    a usage error, a BatchFailed (stopped part-way, the rows written kept) a RunFailed."""

    @functools.wraps(func)
    def command(args) -> int:
        from catchbot.batch import BatchError, BatchFailed

        try:
            return func(args)
        except BatchError as e:
            raise UsageError(str(e)) from None
        except BatchFailed as e:
            raise RunFailed(str(e)) from None

    return command


def _check_workers(args) -> None:
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")


def _out_folder(args) -> Path:
    """OUT, created and checked writable, and locked for the rest of the command (main
    releases it; the kernel does when the process ends, however it ends): a second run into
    OUT is refused, naming the run that holds it. UsageError if not."""
    from catchbot.batch import BatchError, FolderLock, prepare_out_dir

    try:
        out = prepare_out_dir(Path(args.out))
        lock = FolderLock(out)
        stack = getattr(args, "exit_stack", None)
        stack.enter_context(lock) if stack is not None else lock.acquire()
    except BatchError as e:
        raise UsageError(str(e)) from None
    return out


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
    finest = "accuracy" if scenario.continuous else "step"
    print(
        f"\nconverged: {'yes' if study.converged() else 'no'} (verdicts equal at every "
        f"{finest}, position errors within {100 * study.tolerance:g} % of the finest "
        f"{finest}'s); caught or not at every {finest}: "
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


GRID_EPILOG = """\
Exit status: 0 when every throw is caught, 1 when one is not (missed, dropped, an error, or an
invalid throw), 2 for a usage error (one line on stderr, nothing run).
Every throw is checked before anything runs: one that cannot be caught on the catch plane (it
moves away from it, lands first, ...) is not simulated; it gets a row with the verdict
invalid_throw and the reason in its note, `test N: invalid throw: REASON` on stderr, and the
batch goes on.
--resume refuses (exit 2) when OUT's results were made with another scenario or other throws
(another --speed, --elevation, --set, ... ); it may add throws with new test numbers. Damaged
rows of OUT/results.csv (a kill can tear the last one) are dropped and their throws run again.
A run into an OUT that holds a batch's results is refused (exit 2) unless --resume keeps them
or --overwrite replaces them; a run into an OUT another run is using is refused (exit 2),
naming that run. A run that stops part-way (a full disk, a worker killed) says why on one line
and exits 1; the rows written are kept, and --resume runs the rest."""


#: m; the thesis grid's extent (catchbot.batch.GRID_X, GRID_H), a finer grid's by default.
X_RANGE, H_RANGE = (0.0, 0.4), (0.0, 0.35)


def _grid_throws(args) -> list:
    """The BatchThrows the command line asks for: every option given is applied (a range
    without a count: the thesis's count over it), or the combination refused; ValueError if
    it asks wrongly."""
    from catchbot.batch import GRID_H, GRID_X, grid_throws, region_grid, throws_from_file

    grid_options = [
        option
        for option, value in (
            ("--nx", args.nx),
            ("--nh", args.nh),
            ("--x-range", args.x_range),
            ("--h-range", args.h_range),
        )
        if value is not None
    ]
    if args.throws:
        if grid_options:
            raise ValueError(
                f"--throws FILE gives the throws, and {', '.join(grid_options)} make a grid: "
                "give one or the other"
            )
        return throws_from_file(Path(args.throws), args.speed, args.elevation)
    if grid_options:
        xs, hs = region_grid(
            args.x_range or X_RANGE,
            args.h_range or H_RANGE,
            len(GRID_X) if args.nx is None else args.nx,
            len(GRID_H) if args.nh is None else args.nh,
        )
        return grid_throws(xs, hs, args.speed, args.elevation)
    return grid_throws(GRID_X, GRID_H, args.speed, args.elevation)


def _dask_executor(args):
    """(executor, client) of --dask (a local cluster of --workers processes, or the cluster at
    ADDRESS), or (None, None) without it: run_batch's default process pool."""
    if not args.dask:
        return None, None
    import os

    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise UsageError("--dask needs dask: pip install 'catchbot[dask]'") from None
    try:
        if args.dask == "local":
            client = Client(
                LocalCluster(
                    n_workers=args.workers or os.cpu_count(), threads_per_worker=1, processes=True
                )
            )
        else:
            client = Client(args.dask, timeout="10s")
    except OSError as e:
        raise UsageError(f"--dask: cannot reach the cluster at {args.dask} ({e})") from None
    return client.get_executor(), client


def _run_on_cluster(args, throws, scenario, out: Path, stats: dict | None = None):
    """(rows, wall s) of run_batch on --dask's cluster or the local process pool."""
    import time

    from catchbot.batch import BatchError, run_batch

    executor, client = _dask_executor(args)
    start = time.perf_counter()
    try:
        rows = run_batch(
            throws,
            scenario,
            out,
            executor=executor,
            workers=args.workers,
            resume=args.resume,
            stats=stats,
            overwrite=args.overwrite,
        )
    except BatchError as e:
        raise UsageError(str(e)) from None
    finally:
        if client is not None:
            client.close()
    return rows, time.perf_counter() - start


@_batch_command
def cmd_grid(args) -> int:
    from catchbot.batch import INVALID
    from catchbot.report import write_report

    scenario = _scenario(args)
    _check_workers(args)
    try:
        throws = _grid_throws(args)
    except ValueError as e:
        raise UsageError(str(e)) from None
    out = _out_folder(args)

    stats = {}
    rows, wall = _run_on_cluster(args, throws, scenario, out, stats)
    summary = write_report(
        rows,
        out,
        scenario,
        wall_time_s=wall,
        workers=args.workers,
        figures=not args.no_figures,
        throws_run=stats.get("ran"),
    )
    print(summary["table_markdown"])
    print(
        f"\nresults in {out}/ (results.csv, summary.json, report.md"
        + ("" if args.no_figures else ", figures")
        + ")"
    )
    for r in rows:
        if r.get("verdict") == INVALID:
            print(f"test {r['test']}: invalid throw: {r.get('note')}", file=sys.stderr)
        elif r.get("error"):
            print(f"test {r['test']}: {r['error']}", file=sys.stderr)
    by_test = {r["test"]: r for r in rows}
    all_caught = all(by_test.get(str(t.test), {}).get("caught") == "True" for t in throws)
    return EXIT_CAUGHT if all_caught else EXIT_NOT_CAUGHT


@_batch_command
def cmd_region(args) -> int:
    from catchbot.batch import MAX_THROWS
    from catchbot.contact import BALL_MASS, BALL_RADIUS
    from catchbot.metrics import finite_or_none
    from catchbot.region import ThrowDistribution, region_rows, region_throws, write_region

    scenario = _scenario(args)
    distribution = ThrowDistribution()
    _check_workers(args)
    if not 1 <= args.throws <= MAX_THROWS:
        raise UsageError(f"--throws must be in [1, {MAX_THROWS}], got {args.throws}")
    try:
        if args.speed_range:
            distribution.speed_m_s = tuple(args.speed_range)
            distribution.validate_speed("--speed-range")
        distribution.validate()
        throws = region_throws(args.throws, scenario.random_seed, distribution)
    except ValueError as e:
        raise UsageError(str(e)) from None
    out = _out_folder(args)
    rows, wall = _run_on_cluster(args, throws, scenario, out)
    k = scenario.drag.k(BALL_MASS, BALL_RADIUS) if scenario.drag.enabled else 0.0
    summary = write_region(region_rows(rows, throws, k), out, wall, figures=not args.no_figures)
    print(
        json.dumps(
            finite_or_none(
                {
                    key: summary[key]
                    for key in (
                        "throws",
                        "simulated",
                        "caught",
                        "catch_rate",
                        "area_m2_at_95",
                        "area_m2_at_95_too_few_throws",
                        "verdicts",
                        "reached_catch_rate_by_speed_m_s",
                        "wall_time_s",
                    )
                }
            ),
            indent=1,
            allow_nan=False,
        )
    )
    print(
        f"\n{out}/ (region.csv, summary.json, results.csv"
        + ("" if args.no_figures else ", region_*.png")
        + ")"
    )
    errors = [r for r in rows if r.get("error")]
    for r in errors:
        print(f"test {r['test']}: {r['error']}", file=sys.stderr)
    return EXIT_NOT_CAUGHT if errors else EXIT_CAUGHT


def add_region_parser(sub) -> None:
    p = sub.add_parser(
        "region",
        help="where can the arm catch? throws drawn from a wide "
        "distribution, simulated in full, and maps of the catch "
        "rate (region.csv, summary.json, figures)",
    )
    p.add_argument("--throws", type=int, default=1000, help="how many throws (default 1000)")
    p.add_argument(
        "--speed-range",
        nargs=2,
        type=_finite("--speed-range"),
        metavar=("MIN", "MAX"),
        help="launch speeds, m/s (default 3 9; the thesis's: 5.2 5.2)",
    )
    _add_scenario_options(p)
    _add_batch_options(p, "catchbot_out/region", cluster=True)
    p.set_defaults(func=cmd_region)


def add_grid_parser(sub) -> None:
    p = sub.add_parser(
        "grid",
        help="run the thesis's 30-throw grid (or any set of throws) in "
        "parallel, with its table and figures",
        epilog=GRID_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _throw_options(p)
    g = p.add_argument_group("which throws")
    g.add_argument(
        "--nx", type=int, help="columns of a finer grid over --x-range (default the thesis's 5)"
    )
    g.add_argument(
        "--nh", type=int, help="rows of a finer grid over --h-range (default the thesis's 6)"
    )
    g.add_argument(
        "--x-range",
        nargs=2,
        type=_finite("--x-range"),
        metavar=("X0", "X1"),
        help="lateral extent of a finer grid (m, default 0 0.4)",
    )
    g.add_argument(
        "--h-range",
        nargs=2,
        type=_finite("--h-range"),
        metavar=("H0", "H1"),
        help="height extent of a finer grid (m, default 0 0.35)",
    )
    g.add_argument(
        "--throws",
        metavar="FILE",
        type=_path("--throws"),
        help="throws from a CSV or YAML file: columns (keys) test, x, h or test, px, "
        "py, pz, vx, vy, vz, one or the other in a row; test numbers unique (default: the "
        "row number); not with --nx, --nh, --x-range or --h-range",
    )
    _add_scenario_options(p)
    _add_batch_options(p, "catchbot_out/grid", cluster=True)
    p.set_defaults(func=cmd_grid)


def _add_batch_options(p: argparse.ArgumentParser, out: str, cluster: bool = False) -> None:
    """--out, --workers, --resume of a command that runs a batch of throws; with cluster,
    --dask and --no-figures too."""
    r = p.add_argument_group("running")
    r.add_argument(
        "--out",
        default=out,
        type=_path("--out"),
        help=f"output folder (default {out}); one run at a time: a second run into it is "
        "refused, naming the run that holds it",
    )
    r.add_argument("--workers", type=int, help="processes (default: one per core)")
    again = r.add_mutually_exclusive_group()
    again.add_argument(
        "--resume",
        action="store_true",
        help="keep the throws already in OUT/results.csv, run the rest (refused if "
        "OUT was made with another scenario or other throws)",
    )
    again.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the results already in OUT; without it (or --resume) a run into an "
        "OUT that holds results is refused",
    )
    if cluster:
        r.add_argument(
            "--dask",
            metavar="ADDRESS",
            nargs="?",
            const="local",
            help="run on a dask.distributed cluster (ADDRESS, or a local one)",
        )
        r.add_argument("--no-figures", action="store_true", help="skip the figures")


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
