"""Many throws: the thesis's 30-throw grid (chapter 6) or any list, run in parallel on any
``concurrent.futures.Executor`` (a local process pool by default; dask.distributed's
``Client.get_executor()`` or another cluster's executor runs the same code unchanged).

Each finished throw is appended to ``results.csv`` at once, so an interrupted run loses no
finished throw and ``resume=True`` runs only the rest. A throw whose simulation raises is
recorded with its error; the others go on (and a resume tries it again)."""

import concurrent.futures
import csv
import dataclasses
import math
import multiprocessing
import os
import sys
import time
import traceback
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # catchbot.experiment imports Drake: not at the command line's start-up
    from catchbot.experiment import Throw

GRID_X = (0.0, 0.1, 0.2, 0.3, 0.4)  # m, thesis Fig. 6.1 (x_W)
GRID_H = (0.0, 0.07, 0.14, 0.21, 0.28, 0.35)  # m (z_W)


@dataclasses.dataclass
class BatchThrow:
    """One throw of a batch: its test number and the throw (catchbot.experiment.Throw)."""

    test: int
    throw: "Throw"


def grid_throws(xs=GRID_X, hs=GRID_H, speed: float = 5.2, elevation_deg: float = 45.0
                ) -> list[BatchThrow]:
    """The thesis's grid: test number 6 i + j + 1 for xs[i], hs[j] (Fig. 6.21), generalised to
    len(hs) heights per column."""
    from catchbot.experiment import Throw

    throws = []
    for i, x in enumerate(xs):
        for j, h in enumerate(hs):
            throws.append(BatchThrow(len(hs) * i + j + 1,
                                     Throw.at_target(float(x), float(h), speed, elevation_deg)))
    return throws


def region_grid(x_range, h_range, nx: int, nh: int) -> tuple[np.ndarray, np.ndarray]:
    """nx x nh evenly spaced targets over [x0, x1] x [h0, h1] (m)."""
    if nx < 1 or nh < 1:
        raise ValueError(f"the grid needs at least 1 x 1 points, got {nx} x {nh}")
    return np.linspace(*x_range, nx), np.linspace(*h_range, nh)


def throws_from_file(path: Path, speed: float = 5.2, elevation_deg: float = 45.0
                     ) -> list[BatchThrow]:
    """Throws from a CSV or YAML file. Each row or item has either targets `x, h` (the thesis's
    throw at speed/elevation) or a full state `px, py, pz, vx, vy, vz`; `test` is optional."""
    import yaml

    from catchbot.experiment import Throw

    path = Path(path)
    if path.suffix.lower() == ".csv":
        with path.open(newline="") as f:
            rows = list(csv.DictReader(f))
    elif path.suffix.lower() in (".yaml", ".yml"):
        data = yaml.safe_load(path.read_text())
        rows = data.get("throws", data) if isinstance(data, dict) else data
    else:
        raise ValueError(f"{path}: throws must be in a .csv or .yaml file")
    if not isinstance(rows, list) or not rows:
        raise ValueError(f"{path}: no throws found (a list of rows with x, h or px..vz)")
    throws = []
    for k, row in enumerate(rows, start=1):
        try:
            test = int(row.get("test") or k)
            if row.get("x") not in (None, "") and row.get("h") not in (None, ""):
                throw = Throw.at_target(float(row["x"]), float(row["h"]), speed, elevation_deg)
            else:
                throw = Throw([float(row[key]) for key in ("px", "py", "pz")],
                              [float(row[key]) for key in ("vx", "vy", "vz")])
            throws.append(BatchThrow(test, throw))
        except (AttributeError, KeyError, TypeError, ValueError) as e:
            raise ValueError(f"{path}: row {k} must have x, h or px, py, pz, vx, vy, vz "
                             f"({e})") from None
    return throws


# ---------------------------------------------------------------------------------------------
# Running.


def run_one(scenario_yaml: str, item: BatchThrow) -> dict:
    """Simulate one throw (in a worker). Never raises: an error becomes a row with `error`."""
    throw = item.throw
    row = {"test": item.test, "target_x": None, "target_h": None}
    if throw.target is not None:
        row["target_x"], row["target_h"] = throw.target
    try:
        from pydrake.common.yaml import yaml_load_typed

        from catchbot.experiment import run_catch
        from catchbot.scenario import Scenario

        scenario = yaml_load_typed(schema=Scenario, data=scenario_yaml)
        run = run_catch(scenario, throw)
        row.update(run.result.to_dict())
        row["error"] = None
    except Exception as e:  # noqa: BLE001 - a batch records every failure and goes on
        row.update({"verdict": "error", "caught": False, "in_bin": False,
                    "p_WBall0": throw.p_WBall, "v_WBall0": throw.v_WBall,
                    "error": f"{type(e).__name__}: {e}",
                    "traceback": traceback.format_exc(limit=5)})
    return row


def _flatten(row: dict) -> dict:
    """Lists become `name_0, name_1, ...` columns; None becomes an empty cell."""
    flat = {}
    for key, value in row.items():
        if isinstance(value, list | tuple):
            for i, v in enumerate(value):
                flat[f"{key}_{i}"] = v
        else:
            flat[key] = value
    return flat


def _rewrite(path: Path, rows: list[dict]) -> None:
    """results.csv with only these rows (its header kept), replaced atomically."""
    with Path(path).open(newline="") as f:
        header = next(csv.reader(f))
    tmp = Path(path).with_suffix(".csv.tmp")
    with tmp.open("w", newline="") as f:
        writer = csv.DictWriter(f, header, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    os.replace(tmp, path)


def read_results(path: Path) -> list[dict]:
    """The rows of a results.csv (values as strings, as CSV keeps them)."""
    if not Path(path).exists():
        return []
    with Path(path).open(newline="") as f:
        return list(csv.DictReader(f))


class ResultsWriter:
    """Appends rows to results.csv as they come, flushed and synced each (a kill loses
    nothing). A new file gets every column of :func:`result_columns`; an existing one keeps
    its own header."""

    def __init__(self, path: Path):
        self.path = Path(path)
        new = not self.path.exists() or self.path.stat().st_size == 0
        if new:
            fieldnames = result_columns()
        else:
            with self.path.open(newline="") as f:
                fieldnames = next(csv.reader(f))
        self._file = self.path.open("a", newline="")
        self._writer = csv.DictWriter(self._file, fieldnames, extrasaction="ignore")
        if new:
            self._writer.writeheader()
            self._file.flush()

    def write(self, row: dict) -> None:
        self._writer.writerow(_flatten(row))
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        self._file.close()


#: Every column a result row can have, in a stable order (a file starts with all of them).
def result_columns() -> list[str]:
    from catchbot.experiment import CatchResult

    sample = {"test": 0, "target_x": 0.0, "target_h": 0.0}
    for field in dataclasses.fields(CatchResult):
        n = {"catch_point_m": 3, "ball_final_position_m": 3, "peak_torque_nm": 6,
             "impact_torque_nm": 6, "p_WBall0": 3, "v_WBall0": 3, "target": 2}.get(field.name)
        sample[field.name] = [0.0] * n if n else 0
    sample["error"] = ""
    sample["traceback"] = ""
    return list(_flatten(sample))


class Progress:
    """done/total, catches so far, and an estimate of the time left, on one line of stderr."""

    def __init__(self, total: int, already: int = 0, caught: int = 0, stream=None):
        self.total, self.done, self.caught = total, already, caught
        self.start = time.perf_counter()
        self.new = 0
        self.stream = stream or sys.stderr

    def update(self, row: dict) -> None:
        self.done += 1
        self.new += 1
        self.caught += bool(row.get("caught"))
        elapsed = time.perf_counter() - self.start
        left = (self.total - self.done) * elapsed / self.new if self.new else math.nan
        line = (f"{self.done}/{self.total} throws, {self.caught} caught, "
                f"{elapsed:.0f} s elapsed, about {left:.0f} s left")
        if self.stream.isatty():
            self.stream.write(f"\r{line}   ")
        elif self.done == self.total or self.new % max(1, self.total // 10) == 0:
            self.stream.write(line + "\n")  # a log file gets a line now and then
        self.stream.flush()

    def finish(self) -> None:
        if self.stream.isatty():
            self.stream.write("\n")


def default_executor(workers: int | None = None) -> concurrent.futures.Executor:
    """A local process pool, one process per core by default."""
    workers = workers or os.cpu_count() or 1
    # spawn: workers start clean (no state of the parent's Drake objects).
    return concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("spawn"))


def run_batch(throws: list[BatchThrow], scenario, out_dir: Path,
              executor: concurrent.futures.Executor | None = None, workers: int | None = None,
              resume: bool = False, progress: bool = True) -> list[dict]:
    """Run the throws, appending each row to out_dir/results.csv as it finishes.

    With resume, throws whose test number is already in results.csv are not run again, except
    those recorded with an error, which are. Returns every row (earlier and new), in test
    order."""
    from pydrake.common.yaml import yaml_dump_typed

    from catchbot.scenario import Scenario

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    results_path = out_dir / "results.csv"
    if not resume and results_path.exists():
        results_path.unlink()
    earlier = read_results(results_path) if resume else []
    if any(r.get("verdict") == "error" for r in earlier):
        # A throw whose simulation raised is run again (the cause may be gone); its row goes.
        earlier = [r for r in earlier if r.get("verdict") != "error"]
        _rewrite(results_path, earlier)
    done = {int(r["test"]) for r in earlier}
    todo = [t for t in throws if t.test not in done]
    scenario_yaml = yaml_dump_typed(scenario, schema=Scenario)
    (out_dir / "scenario.yaml").write_text(scenario_yaml)

    writer = ResultsWriter(results_path)
    meter = Progress(len(throws), len(throws) - len(todo),
                     sum(r.get("caught") == "True" for r in earlier)) if progress else None
    own = executor is None and todo
    executor = executor or (default_executor(workers) if todo else None)
    new_rows = []
    try:
        if todo:
            futures = {executor.submit(run_one, scenario_yaml, t): t for t in todo}
            try:
                for future in concurrent.futures.as_completed(futures):
                    row = future.result()
                    writer.write(row)
                    new_rows.append(row)
                    if meter:
                        meter.update(row)
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
    finally:
        writer.close()
        if meter:
            meter.finish()
        if own:
            executor.shutdown(wait=False, cancel_futures=True)
    return sorted(read_results(results_path), key=lambda r: int(r["test"]))


# ---------------------------------------------------------------------------------------------
# The command.


def add_grid_parser(sub, add_scenario_options, add_throw_options, finite) -> None:
    p = sub.add_parser("grid", help="run the thesis's 30-throw grid (or any set of throws) in "
                                    "parallel, with its table and figures")
    add_throw_options(p)
    g = p.add_argument_group("which throws")
    g.add_argument("--nx", type=int, help="columns of a finer grid over --x-range")
    g.add_argument("--nh", type=int, help="rows of a finer grid over --h-range")
    g.add_argument("--x-range", nargs=2, type=finite("--x-range"), metavar=("X0", "X1"),
                   default=[0.0, 0.4], help="lateral extent of the grid (m, default 0 0.4)")
    g.add_argument("--h-range", nargs=2, type=finite("--h-range"), metavar=("H0", "H1"),
                   default=[0.0, 0.35], help="height extent of the grid (m, default 0 0.35)")
    g.add_argument("--throws", metavar="FILE",
                   help="throws from a CSV or YAML file (x, h or px, py, pz, vx, vy, vz)")
    add_scenario_options(p)
    r = p.add_argument_group("running")
    r.add_argument("--out", default="catchbot_out/grid",
                   help="output folder (default catchbot_out/grid)")
    r.add_argument("--workers", type=int, help="processes (default: one per core)")
    r.add_argument("--resume", action="store_true",
                   help="keep the throws already in OUT/results.csv, run the rest")
    r.add_argument("--dask", metavar="ADDRESS", nargs="?", const="local",
                   help="run on a dask.distributed cluster (ADDRESS, or a local one)")
    r.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(func=cmd_grid)


def cmd_grid(args) -> int:
    from catchbot.cli import EXIT_CAUGHT, EXIT_NOT_CAUGHT, UsageError, _scenario
    from catchbot.report import write_report

    scenario = _scenario(args)
    try:
        if args.throws:
            throws = throws_from_file(Path(args.throws), args.speed, args.elevation)
        elif args.nx is not None or args.nh is not None:
            xs, hs = region_grid(args.x_range, args.h_range,
                                 len(GRID_X) if args.nx is None else args.nx,
                                 len(GRID_H) if args.nh is None else args.nh)
            throws = grid_throws(xs, hs, args.speed, args.elevation)
        else:
            throws = grid_throws(GRID_X, GRID_H, args.speed, args.elevation)
        if args.workers is not None and args.workers < 1:
            raise ValueError(f"--workers must be >= 1, got {args.workers}")
    except (ValueError, OSError) as e:
        raise UsageError(str(e)) from None

    executor, client = None, None
    if args.dask:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise UsageError("--dask needs dask: pip install 'catchbot[dask]'") from None
        if args.dask == "local":
            client = Client(LocalCluster(n_workers=args.workers or os.cpu_count(),
                                         threads_per_worker=1, processes=True))
        else:
            client = Client(args.dask)
        executor = client.get_executor()
    out = Path(args.out)
    start = time.perf_counter()
    try:
        rows = run_batch(throws, scenario, out, executor=executor, workers=args.workers,
                         resume=args.resume)
    finally:
        if client is not None:
            client.close()
    wall = time.perf_counter() - start
    summary = write_report(rows, out, scenario, wall_time_s=wall, workers=args.workers,
                           figures=not args.no_figures)
    print(summary["table_markdown"])
    print(f"\nresults in {out}/ (results.csv, summary.json, report.md"
          + ("" if args.no_figures else ", figures") + ")")
    errors = [r for r in rows if r.get("error")]
    for r in errors:
        print(f"test {r['test']}: {r['error']}", file=sys.stderr)
    all_caught = len(rows) == len(throws) and all(r.get("caught") == "True" for r in rows)
    return EXIT_CAUGHT if all_caught else EXIT_NOT_CAUGHT


__all__ = ["BatchThrow", "grid_throws", "run_batch", "run_one", "throws_from_file"]
