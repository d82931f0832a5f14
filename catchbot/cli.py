"""The ``catchbot`` command line.

Exit status: 0 when every throw asked for is caught, 1 when one is not, 2 for a usage error
(a one-line message, no traceback)."""

import argparse
import json
import math
import re
import sys
from pathlib import Path

EXIT_CAUGHT, EXIT_NOT_CAUGHT, EXIT_USAGE = 0, 1, 2


class UsageError(Exception):
    """A mistake in what the user asked for."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block) and exit status 2, and negative numbers in
    any float notation as values (argparse alone takes `-4e0` or `-inf` for an option)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE
        )

    def error(self, message):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _finite(name):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{name} must be a finite number, got {text!r}")
        return value

    return parse


def _add_scenario_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("simulation")
    g.add_argument(
        "--scenario",
        default="Defaults",
        help="a named scenario (catchbot/scenarios/scenarios.yaml); default Defaults",
    )
    g.add_argument("--scenario-file", help="a YAML file of named scenarios")
    g.add_argument(
        "--set",
        dest="overrides",
        metavar="YAML",
        help="YAML applied on top of the scenario, e.g. '{plan: {hold_s: 0.3}}'",
    )
    g.add_argument(
        "--contact", choices=["hydroelastic", "point"], help="contact model (default point)"
    )
    g.add_argument(
        "--time-step",
        type=_finite("--time-step"),
        help="the plant's time step in s: 0, a continuous plant under CENIC "
        "(the default); > 0, a discrete SAP plant at that step (Discrete: "
        "0.001)",
    )
    g.add_argument(
        "--catch-point",
        choices=["plane", "path"],
        help="where the arm catches: where the ball crosses the catch plane (the "
        "thesis's; default), or anywhere on its predicted path it can",
    )
    g.add_argument(
        "--ik",
        choices=["robust", "thesis"],
        help="IK method: robust (damped least squares, exact Jacobian; default) or "
        "thesis (Newton-Raphson, forward-difference Jacobian)",
    )
    s = p.add_argument_group("sensing (any of these turns the camera on; see --scenario Camera)")
    s.add_argument(
        "--noise-mm",
        type=_finite("--noise-mm"),
        metavar="SIGMA",
        help="the camera's position noise per axis, mm (Camera: 5)",
    )
    s.add_argument(
        "--sensor-rate",
        type=_finite("--sensor-rate"),
        metavar="HZ",
        help="the camera's rate, Hz (Camera: 100)",
    )
    s.add_argument(
        "--latency",
        type=_finite("--latency"),
        metavar="S",
        help="the camera's latency, s (Camera: 0.03)",
    )
    s.add_argument("--drag", action="store_true", help="air drag on the ball")
    s.add_argument("--seed", type=int, help="the scenario's random_seed (default 0)")


def _scenario(args):
    import yaml

    from catchbot.scenario import load_scenario

    try:
        scenario = load_scenario(args.scenario, args.scenario_file, args.overrides)
    except (RuntimeError, ValueError, OSError, AssertionError, yaml.YAMLError) as e:
        # (Drake's yaml_load_typed raises AssertionError for a value that is not a mapping.)
        raise UsageError(f"bad scenario: {e}") from None
    if args.contact:
        scenario.contact.model = args.contact
    if args.time_step is not None:
        scenario.plant.time_step = args.time_step
    if args.ik:
        scenario.ik.method = args.ik
    if args.catch_point:
        scenario.plan.catch_point = args.catch_point
    camera = {
        "noise_m": None if args.noise_mm is None else 1e-3 * args.noise_mm,
        "rate_hz": args.sensor_rate,
        "latency_s": args.latency,
    }
    for name, value in camera.items():
        if value is not None:
            setattr(scenario.sensing, name, value)
            scenario.sensing.mode = "camera"
    if args.drag:
        scenario.drag.enabled = True
    if args.seed is not None:
        scenario.random_seed = args.seed
    try:
        scenario.validate()
    except ValueError as e:
        raise UsageError(str(e)) from None
    return scenario


def _throw_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("throw")
    g.add_argument(
        "--speed", type=_finite("--speed"), default=5.2, help="throw speed in m/s (default 5.2)"
    )
    g.add_argument(
        "--elevation",
        type=_finite("--elevation"),
        default=45.0,
        help="throw elevation in deg (default 45)",
    )


# ---------------------------------------------------------------------------------------------


def cmd_show_arm(args) -> int:
    from catchbot.render import draw_arm

    out = draw_arm(args.out, html=args.html, renderer=args.renderer)
    print(f"wrote {out}" + (f" and {args.html}" if args.html else ""))
    return EXIT_CAUGHT


def writable_dir(option: str, path: str) -> Path:
    """The folder `path`, created if need be; UsageError if it cannot be made or written."""
    import tempfile

    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as e:
        raise UsageError(f"{option}: cannot write to {path} ({e.strerror or e})") from None
    return folder


def writable_file(option: str, path: str) -> Path:
    """The file `path`, checked writable (its folder created) before any simulation."""
    file = Path(path)
    if file.is_dir():
        raise UsageError(f"{option}: {path} is a folder; give a file name")
    writable_dir(option, str(file.resolve().parent))
    try:
        with file.open("a"):
            pass
    except OSError as e:
        raise UsageError(f"{option}: cannot write {path} ({e.strerror or e})") from None
    return file


def cmd_catch(args) -> int:
    from catchbot.ballistics import BallFlightError
    from catchbot.experiment import Throw, run_catch

    scenario = _scenario(args)
    try:
        if args.target is not None:
            if args.ball_position or args.ball_velocity:
                raise UsageError("give either --target or --ball-position/--ball-velocity")
            throw = Throw.at_target(*args.target, speed=args.speed, elevation_deg=args.elevation)
        elif args.ball_position and args.ball_velocity:
            throw = Throw(list(args.ball_position), list(args.ball_velocity))
        else:
            raise UsageError("give --target X H, or both --ball-position and --ball-velocity")
        throw.validate(scenario)
    except BallFlightError as e:
        raise UsageError(str(e)) from None

    # Outputs are checked before simulating: a bad path must not cost a whole simulation.
    if args.plots:
        writable_dir("--plots", args.plots)
    meshcat = None
    if args.html:
        writable_file("--html", args.html)
        from pydrake.geometry import Meshcat

        meshcat = Meshcat()
    run = run_catch(scenario, throw, meshcat=meshcat, html=args.html, run_to_end=args.full_run)
    result = run.result
    if args.plots:
        from catchbot.plots import plot_catch

        plot_catch(run, Path(args.plots))
    if args.json:
        print(json.dumps(result.to_dict(), allow_nan=False))
    else:
        print(format_result(result))
        if args.plots:
            print(f"plots in {args.plots}/")
        if args.html:
            print(f"recording in {args.html}")
    return EXIT_CAUGHT if result.caught else EXIT_NOT_CAUGHT


def cmd_bounce(args) -> int:
    from catchbot.bounce import bounce_table, format_bounce_table
    from catchbot.contact import MATERIALS
    from catchbot.scenario import MIN_TIME_STEP_S

    for name in (args.ball, *args.surfaces):
        if name not in MATERIALS:
            raise UsageError(f"no material {name!r}; there are {sorted(MATERIALS)}")
    if not all(0.1 <= v <= 30.0 for v in args.speeds):
        raise UsageError(f"--speeds must be in [0.1, 30] m/s, got {args.speeds}")
    if not MIN_TIME_STEP_S <= args.time_step <= 0.01:
        raise UsageError(
            f"--time-step must be in [{MIN_TIME_STEP_S:g}, 0.01] s, got {args.time_step}"
        )
    from catchbot.bounce import FINE_ACCURACY_FRACTION
    from catchbot.scenario import ACCURACY_RANGE

    low = ACCURACY_RANGE[0] / FINE_ACCURACY_FRACTION  # the finer column's within the range
    if args.accuracy and not low <= args.accuracy <= ACCURACY_RANGE[1]:
        raise UsageError(
            f"--accuracy must be 0 or in [{low:g}, {ACCURACY_RANGE[1]:g}] (a "
            f"sixteenth of it is run too), got {args.accuracy}"
        )
    accuracy = args.accuracy if args.accuracy else None  # 0: no CENIC column
    rows = bounce_table(
        args.ball, args.surfaces, args.speeds, args.contact, args.time_step, accuracy, args.shapes
    )
    print(format_bounce_table(rows, args.ball, args.time_step, accuracy))
    return EXIT_CAUGHT


def cmd_convergence(args) -> int:
    from catchbot.batch import BatchError, grid_throws, throws_from_file
    from catchbot.convergence import CENTRE_AND_CORNERS, run_study
    from catchbot.scenario import MIN_TIME_STEP_S

    scenario = _scenario(args)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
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
    print(
        f"{len(throws)} throws x {len(models)} contact models x {what} into {args.out}/",
        file=sys.stderr,
    )
    try:
        study = run_study(
            scenario, throws, Path(args.out), models, workers=args.workers, resume=args.resume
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


def cmd_sweep(args) -> int:
    from catchbot.batch import BatchError, prepare_out_dir
    from catchbot.sweep import run_sweep

    scenario = _scenario(args)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    try:
        out = prepare_out_dir(Path(args.out))
        sweep = run_sweep(
            scenario,
            args.target,
            out,
            args.elevations,
            args.speeds,
            workers=args.workers,
            resume=args.resume,
        )
    except (BatchError, ValueError, OSError) as e:
        raise UsageError(str(e)) from None
    print(f"throws to ({args.target[0]:g}, {args.target[1]:g}) m on the catch plane:\n")
    print(sweep.table())
    lines = sweep.explanations()
    if lines:
        print("\nnot caught:")
        print("\n".join(f"- {line}" for line in lines))
    print(f"\n{sweep.caught()} / {len(sweep.rows)} caught; {out}/ (results.csv, sweep.md)")
    return EXIT_CAUGHT if sweep.caught() == len(sweep.rows) else EXIT_NOT_CAUGHT


def cmd_camera_study(args) -> int:
    from catchbot.batch import BatchError, grid_throws
    from catchbot.camera_study import run_study, seed_table, study_table

    scenario = _scenario(args)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    for option, values, low, high in (
        ("--noises-mm", args.noises_mm, 0.0, 100.0),
        ("--rates-hz", args.rates_hz, 1.0, 1000.0),
    ):
        if values and not all(low <= v <= high for v in values):
            raise UsageError(f"{option} must be in [{low:g}, {high:g}], got {_listed(values)}")
    if len(set(args.seeds)) != len(args.seeds):
        raise UsageError(f"--seeds repeats a seed: {' '.join(map(str, args.seeds))}")
    out = writable_dir("--out", args.out)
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
    (out / "study.json").write_text(json.dumps([c.summary() for c in cells], indent=1) + "\n")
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
rows of OUT/results.csv (a kill can tear the last one) are dropped and their throws run again."""


def _grid_throws(args) -> list:
    """The BatchThrows the command line asks for; ValueError (or OSError) if it asks wrongly."""
    from catchbot.batch import GRID_H, GRID_X, grid_throws, region_grid, throws_from_file

    if args.throws:
        return throws_from_file(Path(args.throws), args.speed, args.elevation)
    if args.nx is not None or args.nh is not None:
        xs, hs = region_grid(
            args.x_range,
            args.h_range,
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
        )
    except BatchError as e:
        raise UsageError(str(e)) from None
    finally:
        if client is not None:
            client.close()
    return rows, time.perf_counter() - start


def cmd_grid(args) -> int:

    from catchbot.batch import INVALID, prepare_out_dir
    from catchbot.report import write_report

    scenario = _scenario(args)
    try:
        throws = _grid_throws(args)
        if args.workers is not None and args.workers < 1:
            raise ValueError(f"--workers must be >= 1, got {args.workers}")
        out = prepare_out_dir(Path(args.out))
    except (ValueError, OSError) as e:
        raise UsageError(str(e)) from None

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


def cmd_region(args) -> int:
    from catchbot.batch import prepare_out_dir
    from catchbot.contact import BALL_MASS, BALL_RADIUS
    from catchbot.region import ThrowDistribution, region_rows, region_throws, write_region

    scenario = _scenario(args)
    distribution = ThrowDistribution()
    if args.speed_range:
        distribution.speed_m_s = tuple(args.speed_range)
    try:
        distribution.validate()
        if not 1 <= args.throws <= 1_000_000:
            raise ValueError(f"--throws must be in [1, 1000000], got {args.throws}")
        if args.workers is not None and args.workers < 1:
            raise ValueError(f"--workers must be >= 1, got {args.workers}")
        out = prepare_out_dir(Path(args.out))
    except (ValueError, OSError) as e:
        raise UsageError(str(e)) from None
    throws = region_throws(args.throws, scenario.random_seed, distribution)
    rows, wall = _run_on_cluster(args, throws, scenario, out)
    k = scenario.drag.k(BALL_MASS, BALL_RADIUS) if scenario.drag.enabled else 0.0
    summary = write_region(region_rows(rows, throws, k), out, wall, figures=not args.no_figures)
    print(
        json.dumps(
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
            },
            indent=1,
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


def _add_region_parser(sub) -> None:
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


def _add_grid_parser(sub) -> None:
    p = sub.add_parser(
        "grid",
        help="run the thesis's 30-throw grid (or any set of throws) in "
        "parallel, with its table and figures",
        epilog=GRID_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _throw_options(p)
    g = p.add_argument_group("which throws")
    g.add_argument("--nx", type=int, help="columns of a finer grid over --x-range")
    g.add_argument("--nh", type=int, help="rows of a finer grid over --h-range")
    g.add_argument(
        "--x-range",
        nargs=2,
        type=_finite("--x-range"),
        metavar=("X0", "X1"),
        default=[0.0, 0.4],
        help="lateral extent of the grid (m, default 0 0.4)",
    )
    g.add_argument(
        "--h-range",
        nargs=2,
        type=_finite("--h-range"),
        metavar=("H0", "H1"),
        default=[0.0, 0.35],
        help="height extent of the grid (m, default 0 0.35)",
    )
    g.add_argument(
        "--throws",
        metavar="FILE",
        help="throws from a CSV or YAML file: columns (keys) test, x, h or test, px, "
        "py, pz, vx, vy, vz; test numbers unique (default: the row number)",
    )
    _add_scenario_options(p)
    _add_batch_options(p, "catchbot_out/grid", cluster=True)
    p.set_defaults(func=cmd_grid)


def format_result(r) -> str:
    def vec(v):
        return "(" + ", ".join(f"{x:.3f}" for x in v) + ")" if v is not None else "-"

    def num(x, fmt=".3f"):
        return format(x, fmt) if x is not None else "-"

    lines = [
        f"verdict: {r.verdict}" + (f"  ({r.note})" if r.note else ""),
        f"  catch: t = {num(r.catch_time_s)} s at {vec(r.catch_point_m)} m (W); impact "
        f"{num(r.impact_time_s)} s; held {num(r.held_from_s)} - {num(r.held_until_s)} s; "
        f"release {num(r.release_time_s)} s",
        f"  ball at the end: {vec(r.ball_final_position_m)} m, {r.ball_final_speed_m_s:.3f} m/s;"
        f" in the bin: {'yes' if r.in_bin else 'no'}; first touched by: {r.first_touch or '-'}"
        + (
            f"; the arm's links touched it at {r.arm_touch_s:.3f} s"
            if r.arm_touch_s is not None
            else ""
        ),
        f"  impact: {num(r.impact_speed_m_s, '.2f')} m/s relative to the palm; rebound "
        f"{num(r.rebound_mm, '.1f')} mm",
        f"  position error: max {r.max_position_error_mm:.2f} mm (before the catch "
        f"{r.max_position_error_before_catch_mm:.2f}), mean {r.mean_position_error_mm:.2f} mm",
        f"  orientation error (Euler): max {r.max_orientation_error_deg:.2f} deg (before the "
        f"catch {r.max_orientation_error_before_catch_deg:.2f}), mean "
        f"{r.mean_orientation_error_deg:.3f} deg; geodesic max {r.max_geodesic_error_deg:.2f} deg",
        "  peak torque (N m): " + ", ".join(f"{x:.1f}" for x in r.peak_torque_nm),
        *(
            f"  {phase + ':':18s} "
            + ", ".join(f"{x:.1f}" for x in getattr(r, f"peak_torque_{phase}_nm"))
            for phase in ("reach", "closing", "impact", "carry", "release")
        ),
        "  peak / limit:      " + ", ".join(f"{x:.2f}" for x in r.peak_torque_over_limit),
        *(
            [
                f"  the planned motion needs at most {r.plan_torque_ratio:.2f} of a joint's torque "
                "limit (inverse dynamics; the impact not included)"
            ]
            if r.plan_torque_ratio is not None
            else []
        ),
        f"  ik {r.ik_method} ({num(r.ik_iterations_mean, '.2f')} iterations/step), contact "
        f"{r.contact_model}, "
        + (f"cenic, accuracy {r.accuracy:g}" if r.accuracy else f"step {r.time_step_s:g} s")
        + "; catch orientation shortfall "
        f"{num(r.catch_orientation_shortfall_deg, '.2f')} deg; palm roll "
        f"{num(r.catch_roll_deg, '.0f')} deg; the ball's path {num(r.catch_clearance_mm, '.0f')}"
        f" mm from the arm's links; the shoulder {r.shoulder_excess_deg:.1f} deg past its human "
        "ranges at most",
        f"  simulated {r.sim_time_s:.2f} s in {r.wall_time_s:.2f} s of wall time "
        f"(real-time factor {r.sim_time_s / r.wall_time_s:.2f})",
    ]
    return "\n".join(lines)


def _add_batch_options(p: argparse.ArgumentParser, out: str, cluster: bool = False) -> None:
    """--out, --workers, --resume of a command that runs a batch of throws; with cluster,
    --dask and --no-figures too."""
    r = p.add_argument_group("running")
    r.add_argument("--out", default=out, help=f"output folder (default {out})")
    r.add_argument("--workers", type=int, help="processes (default: one per core)")
    r.add_argument(
        "--resume",
        action="store_true",
        help="keep the throws already in OUT/results.csv, run the rest (refused if "
        "OUT was made with another scenario or other throws)",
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


def _listed(values) -> str:
    return " ".join(f"{v:g}" for v in values)


def build_parser() -> argparse.ArgumentParser:
    from catchbot.sweep import DEFAULT_ELEVATIONS_DEG, DEFAULT_SPEEDS_M_S

    parser = _Parser(
        prog="catchbot",
        description="A humanoid arm on Drake that catches a thrown ball (a reproduction of a "
        "2013 Purdue MS thesis). World frame W: z up, origin at the shoulder.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("show-arm", help="draw the arm at the home pose (PNG, headless)")
    p.add_argument("--out", default="arm.png", help="PNG file to write (default arm.png)")
    p.add_argument("--html", help="also write a Meshcat static HTML scene")
    p.add_argument(
        "--renderer",
        choices=["vtk", "matplotlib"],
        default="vtk",
        help="Drake's VTK renderer (default) or a matplotlib sketch",
    )
    p.set_defaults(func=cmd_show_arm)

    p = sub.add_parser("catch", help="simulate one throw and catch")
    g = p.add_argument_group("what to throw")
    g.add_argument(
        "--target",
        nargs=2,
        type=_finite("--target"),
        metavar=("X", "H"),
        help="the thesis's throw, crossing the catch plane at (X, 0.35, H) m in W",
    )
    g.add_argument(
        "--ball-position",
        nargs=3,
        type=_finite("--ball-position"),
        metavar=("X", "Y", "Z"),
        help="any throw: initial position in W (m)",
    )
    g.add_argument(
        "--ball-velocity",
        nargs=3,
        type=_finite("--ball-velocity"),
        metavar=("VX", "VY", "VZ"),
        help="... and velocity in W (m/s)",
    )
    _throw_options(p)
    _add_scenario_options(p)
    o = p.add_argument_group("output")
    o.add_argument("--json", action="store_true", help="print one JSON object")
    o.add_argument("--plots", metavar="DIR", help="write PNG figures (Figs. 6.15-6.20) to DIR")
    o.add_argument("--html", metavar="FILE", help="write a Meshcat recording (static HTML)")
    o.add_argument(
        "--full-run",
        action="store_true",
        help="simulate to the run's time bound even once the outcome is decided "
        "(a missed ball's run otherwise ends when it lies on the floor): "
        "figures and recording of the whole run, the same verdict",
    )
    p.set_defaults(func=cmd_catch)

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

    p = sub.add_parser(
        "bounce",
        help="the ball's bounce on a rigid surface and on the pads: "
        "simulated under CENIC, on a discrete plant, and the "
        "contact law without a time step",
    )
    p.add_argument("--ball", default="rubber_ball", help="ball material (default rubber_ball)")
    p.add_argument(
        "--surfaces",
        nargs="+",
        default=["rigid", "padding"],
        metavar="MATERIAL",
        help="surface materials (default rigid padding)",
    )
    p.add_argument(
        "--shapes",
        nargs="+",
        choices=["slab", "digit", "cored_digit"],
        default=["slab"],
        help="surface shapes: a flat pad (slab, the default), a digit's 9 mm pad "
        "capsule hit on its side, and that pad around a 3.5 mm rigid bone",
    )
    p.add_argument(
        "--speeds",
        nargs="+",
        type=_finite("--speeds"),
        default=[3.0, 5.0, 7.0],
        metavar="V",
        help="impact speeds in m/s (default 3 5 7)",
    )
    p.add_argument(
        "--contact",
        nargs="+",
        choices=["point", "hydroelastic"],
        default=["point", "hydroelastic"],
        help="contact models (default both)",
    )
    p.add_argument(
        "--time-step",
        type=_finite("--time-step"),
        default=1e-3,
        help="also on a discrete plant at this step in s (default 0.001, the "
        "Discrete scenario's) and a quarter of it",
    )
    from catchbot.scenario import DEFAULT_ACCURACY

    p.add_argument(
        "--accuracy",
        type=_finite("--accuracy"),
        default=DEFAULT_ACCURACY,
        help="on the continuous plant under CENIC at this accuracy and a sixteenth "
        f"of it (about a quarter of the step; default {DEFAULT_ACCURACY:g}, "
        "the default scenario's; 0: not)",
    )
    p.set_defaults(func=cmd_bounce)

    _add_grid_parser(sub)
    _add_region_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USAGE
    try:
        return args.func(args)
    except UsageError as e:
        print(f"catchbot {args.command}: error: {' '.join(str(e).split())}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("catchbot: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`catchbot ... | head`): no traceback
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_NOT_CAUGHT


if __name__ == "__main__":
    sys.exit(main())
