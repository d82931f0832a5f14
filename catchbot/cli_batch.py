"""The command line's batch commands: grid, region, sweep, camera-study and convergence, each
a batch (or several) of throws in an output folder (catchbot.batch)."""

import argparse
import functools
import json
import sys
from pathlib import Path

from catchbot.cli_common import (
    EXIT_CAUGHT,
    EXIT_NOT_CAUGHT,
    RunFailed,
    UsageError,
    _add_scenario_options,
    _finite,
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
    if scenario.throw.enabled:
        from catchbot.throw_report import format_throw_summary, write_throw_summary

        print("\n" + format_throw_summary(write_throw_summary(rows, out)))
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
    if scenario.throw.enabled:  # a throw back succeeds when every ball is thrown
        all_caught = all(by_test.get(str(t.test), {}).get("verdict") == "thrown" for t in throws)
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
