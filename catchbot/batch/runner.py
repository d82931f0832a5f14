"""Running a batch: each throw checked, then simulated on any ``concurrent.futures.Executor``
(a local process pool by default), each row appended to the folder's results as it finishes."""

import collections
import concurrent.futures
import math
import multiprocessing
import os
import sys
import threading
import time
import traceback
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from catchbot.batch.lock import FolderLock
from catchbot.batch.store import (
    RESULTS_FILE,
    SCENARIO_FILE,
    BatchError,
    BatchFailed,
    ResultsWriter,
    _resume,
    _short,
    _throw_record,
    _write_throws_record,
    check_fresh,
    prepare_out_dir,
    read_results,
    write_atomically,
)
from catchbot.batch.throws import BatchThrow
from catchbot.batch.verdicts import INVALID
from catchbot.experiment import run_catch
from catchbot.scenario import Scenario

# ---------------------------------------------------------------------------------------------
# Running.


def _row_start(item: BatchThrow) -> dict:
    row = {"test": item.test, "target_x": None, "target_h": None, "throw_to": item.throw.throw_to}
    if item.throw.target is not None:
        row["target_x"], row["target_h"] = item.throw.target
    return row


def run_one(scenario_yaml: str, item: BatchThrow) -> dict:
    """Simulate one throw (in a worker). Never raises: an error becomes a row with `error`."""
    throw = item.throw
    row = _row_start(item)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=scenario_yaml)
        run = run_catch(scenario, throw)
        row.update(run.result.to_dict())
        row["error"] = None
    except Exception as e:  # noqa: BLE001 - a batch records every failure and goes on
        row.update(
            {
                "verdict": "error",
                "caught": False,
                "in_bin": False,
                "p_WBall0": throw.p_WBall,
                "v_WBall0": throw.v_WBall,
                "error": f"{type(e).__name__}: {e}",
                "traceback": traceback.format_exc(limit=5),
            }
        )
    return row


def invalid_row(item: BatchThrow, scenario) -> dict | None:
    """The row of a throw that Throw.validate(scenario) rejects (verdict invalid_throw, the
    reason in `note`), or None for a throw that can be simulated."""
    try:
        item.throw.validate(scenario)
    except ValueError as e:  # BallFlightError, and any bound validate checks
        row = _row_start(item)
        row.update(
            {
                "verdict": INVALID,
                "caught": False,
                "in_bin": False,
                "p_WBall0": list(item.throw.p_WBall),
                "v_WBall0": list(item.throw.v_WBall),
                "note": " ".join(str(e).split()),
                "error": None,
            }
        )
        return row
    return None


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
        line = (
            f"{self.done}/{self.total} throws, {self.caught} caught, "
            f"{elapsed:.0f} s elapsed, about {left:.0f} s left"
        )
        if self.stream.isatty():
            self.stream.write(f"\r{line}   ")
        elif self.done == self.total or self.new % max(1, self.total // 10) == 0:
            self.stream.write(line + "\n")  # a log file gets a line now and then
        self.stream.flush()

    def finish(self) -> None:
        if self.stream.isatty():
            self.stream.write("\n")


def _exit_with_parent(parent_pid: int, period_s: float = 0.2) -> None:
    """(A pool worker's initializer.) Ends this process as soon as its parent is gone: a
    parent killed with SIGKILL cannot tell its workers, which would otherwise wait forever on
    their task pipe (and keep multiprocessing's resource tracker alive with them)."""

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(period_s)
        os._exit(1)

    threading.Thread(target=watch, name="catchbot-parent-watch", daemon=True).start()


def default_executor(workers: int | None = None) -> concurrent.futures.Executor:
    """A local process pool, one process per core by default; its workers end with this
    process, however it ends."""
    workers = workers or os.cpu_count() or 1
    # spawn: workers start clean (no state of the parent's Drake objects).
    return concurrent.futures.ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_exit_with_parent,
        initargs=(os.getpid(),),
    )


def _check_unique(throws: list[BatchThrow]) -> None:
    """BatchError naming the test numbers that more than one throw has."""
    counts = collections.Counter(t.test for t in throws)
    twice = sorted(test for test, n in counts.items() if n > 1)
    if twice:
        raise BatchError(
            f"test numbers must be unique: test {_short(twice)} is given more than once"
        )


def run_batch(
    throws: list[BatchThrow],
    scenario,
    out_dir: Path,
    executor: concurrent.futures.Executor | None = None,
    workers: int | None = None,
    resume: bool = False,
    progress: bool = True,
    stats: dict | None = None,
    overwrite: bool = True,
) -> list[dict]:
    """Run the throws, appending each row to out_dir/results.csv as it finishes.

    Throws that Throw.validate rejects are not simulated: each gets an invalid_throw row at
    once. With resume, throws whose test number is already in results.csv are not run again,
    except those recorded with an error, which are; BatchError when the folder's results
    were made with another scenario or other throws (see the package's docstring), when
    out_dir cannot be written, when another process holds its lock (catchbot.batch.lock), or
    (overwrite false, without resume) when it already holds a batch, before anything runs.
    BatchFailed when the batch stops part-way (a full disk, a worker process that died): the
    rows written before are kept, and a resume runs the rest. Returns every row of the folder
    (earlier and new), in test order. `stats`, if given, gets "ran": the number of rows this
    call wrote."""
    _check_unique(throws)
    out_dir = prepare_out_dir(out_dir)
    with FolderLock(out_dir):
        return _run_locked(
            throws, scenario, out_dir, executor, workers, resume, progress, stats, overwrite
        )


def _os_reason(e: OSError) -> str:
    """'results.csv: No space left on device' (the file's name, if the error has one)."""
    name = Path(e.filename).name if e.filename else None
    return f"{name}: {e.strerror or e}" if name else str(e.strerror or e)


def _run_locked(throws, scenario, out_dir, executor, workers, resume, progress, stats, overwrite):
    results_path = out_dir / RESULTS_FILE
    scenario_yaml = yaml_dump_typed(scenario, schema=Scenario)
    try:
        if resume:
            earlier = _resume(out_dir, scenario_yaml, throws)
        else:
            if not overwrite:
                check_fresh(out_dir)
            if results_path.is_dir():
                raise IsADirectoryError(21, "Is a directory", str(results_path))
            results_path.unlink(missing_ok=True)
            earlier = []
            write_atomically(out_dir / SCENARIO_FILE, scenario_yaml)
            _write_throws_record(out_dir, {t.test: _throw_record(t) for t in throws})
        writer = ResultsWriter(results_path)
    except OSError as e:
        raise BatchError(
            f"cannot use the output folder {out_dir} ({_os_reason(e)}); nothing was run"
        ) from None

    done = {int(r["test"]) for r in earlier}
    todo = [t for t in throws if t.test not in done]
    invalid = [row for row in (invalid_row(t, scenario) for t in todo) if row is not None]
    todo = [t for t in todo if t.test not in {row["test"] for row in invalid}]
    meter = (
        Progress(
            len(throws), len(throws) - len(todo), sum(r.get("caught") == "True" for r in earlier)
        )
        if progress
        else None
    )
    own = executor is None and todo
    executor = executor or (default_executor(workers) if todo else None)
    ran = 0

    def kept() -> str:
        return (
            f"the {len(earlier) + ran} rows written are kept in {results_path}: run again "
            "with --resume to run the rest"
        )

    try:
        for row in invalid:
            writer.write(row)
            ran += 1
        if todo:
            futures = {executor.submit(run_one, scenario_yaml, t): t for t in todo}
            failed = []  # (test, exception): run_one never raises, its executor may
            try:
                for future in concurrent.futures.as_completed(futures):
                    try:
                        row = future.result()
                    except Exception as e:  # noqa: BLE001 - the others' rows are still written
                        failed.append((futures[future].test, e))
                        continue
                    writer.write(row)
                    ran += 1
                    if meter:
                        meter.update(row)
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
            if failed:
                raise BatchFailed(f"{_failure(failed, [t.test for t in todo], executor)}; {kept()}")
    except OSError as e:
        raise BatchFailed(f"cannot write the results ({_os_reason(e)}); {kept()}") from None
    finally:
        try:
            writer.close()
        except OSError:
            pass  # every row written was synced: what it held is on disk
        if meter:
            meter.finish()
        if own:
            executor.shutdown(wait=False, cancel_futures=True)
        if stats is not None:
            stats["ran"] = ran
    return sorted(read_results(results_path), key=lambda r: int(r["test"]))


def _failure(failed: list, order: list[int], executor) -> str:
    """What stopped a batch: a worker that died while running 'test 3' (or 'one of tests 3,
    4': the first unfinished throws in the order given, as many as the pool's workers), or the
    first throw its executor could not run and why."""
    position = {test: k for k, test in enumerate(order)}
    failed = sorted(failed, key=lambda f: position[f[0]])
    broken = [test for test, e in failed if isinstance(e, concurrent.futures.BrokenExecutor)]
    if broken:
        tests = broken[: max(1, int(getattr(executor, "_max_workers", 1) or 1))]
        which = f"test {tests[0]}" if len(tests) == 1 else f"one of tests {_short(tests)}"
        return f"a worker process died (killed, or out of memory?) while running {which}"
    test, e = failed[0]
    return f"test {test} could not be run ({type(e).__name__}: {' '.join(str(e).split())})"
