"""Many throws: the thesis's 30-throw grid (chapter 6) or any list, run in parallel on any
``concurrent.futures.Executor`` (a local process pool by default; dask.distributed's
``Client.get_executor()`` or another cluster's executor runs the same code unchanged).

An output folder holds one batch:

- ``results.csv``: one row per throw, appended (flushed and synced) as each finishes, so an
  interrupted run loses no finished throw;
- ``scenario.yaml`` and ``throws.yaml``: the scenario and the throws the rows were made with.

Every throw is checked (``Throw.validate``) before anything runs: one that cannot be caught
on the catch plane is not simulated but recorded at once as a row with the verdict
``invalid_throw`` and the reason in its ``note``; the batch goes on. A throw whose simulation
raises is recorded with verdict ``error`` and its error; the others go on.

``resume=True`` keeps the rows already in results.csv and runs only the rest. It refuses
(:class:`BatchError`) when the scenario differs from the folder's scenario.yaml, or when a throw
has the test number of a recorded throw (in throws.yaml or in a row) but another initial state
or target: rows made with other settings are never mixed in. A resume may add throws (new test
numbers): the folder's record grows. Damaged rows (torn by a kill, a wrong number of fields, a
test number that is not a number or not one of the batch's, a repeated test) are dropped and
their throws run again; so are the ``error`` rows. The file is then rewritten atomically with
every intact row kept byte for byte. A run without resume starts the folder over."""

import collections
import concurrent.futures
import csv
import dataclasses
import itertools
import math
import multiprocessing
import os
import sys
import tempfile
import threading
import time
import traceback
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # catchbot.experiment imports Drake: not at the command line's start-up
    from catchbot.experiment import Throw

GRID_X = (0.0, 0.1, 0.2, 0.3, 0.4)  # m, thesis Fig. 6.1 (x_W)
GRID_H = (0.0, 0.07, 0.14, 0.21, 0.28, 0.35)  # m (z_W)

RESULTS_FILE, SCENARIO_FILE, THROWS_FILE = "results.csv", "scenario.yaml", "throws.yaml"
#: The columns (CSV) or keys (YAML) a throws file may have.
THROW_COLUMNS = ("test", "x", "h", "px", "py", "pz", "vx", "vy", "vz")
INVALID = "invalid_throw"  # the verdict of a throw that is not simulated (see Throw.validate)


class BatchError(ValueError):
    """A batch that cannot start as asked (its output folder, or a resume that would mix
    results); the message says why, on one line."""


@dataclasses.dataclass
class BatchThrow:
    """One throw of a batch: its test number and the throw (catchbot.experiment.Throw)."""

    test: int
    throw: "Throw"


def grid_throws(
    xs=GRID_X, hs=GRID_H, speed: float = 5.2, elevation_deg: float = 45.0
) -> list[BatchThrow]:
    """The thesis's grid: test number 6 i + j + 1 for xs[i], hs[j] (Fig. 6.21), generalised to
    len(hs) heights per column."""
    from catchbot.experiment import Throw

    throws = []
    for i, x in enumerate(xs):
        for j, h in enumerate(hs):
            throws.append(
                BatchThrow(
                    len(hs) * i + j + 1, Throw.at_target(float(x), float(h), speed, elevation_deg)
                )
            )
    return throws


def region_grid(x_range, h_range, nx: int, nh: int) -> tuple[np.ndarray, np.ndarray]:
    """nx x nh evenly spaced targets over [x0, x1] x [h0, h1] (m)."""
    if nx < 1 or nh < 1:
        raise ValueError(f"the grid needs at least 1 x 1 points, got {nx} x {nh}")
    return np.linspace(*x_range, nx), np.linspace(*h_range, nh)


# ---------------------------------------------------------------------------------------------
# Throws files.


def throws_from_file(
    path: Path, speed: float = 5.2, elevation_deg: float = 45.0
) -> list[BatchThrow]:
    """Throws from a CSV or YAML file. Each row or item has either targets `x, h` (the thesis's
    throw at speed/elevation) or a full state `px, py, pz, vx, vy, vz`; `test` is optional (the
    row number). ValueError, naming the file and the row, for anything else: a file that
    cannot be read or parsed, a column or key not in THROW_COLUMNS, a CSV row with more cells
    than its header, a test number given twice."""
    path = Path(path)
    throws, rows_of = [], {}
    for k, row in enumerate(_throw_rows(path), start=1):
        item = _throw_from_row(path, k, row, speed, elevation_deg)
        if item.test in rows_of:
            raise ValueError(
                f"{path}: test {item.test} is given twice (rows {rows_of[item.test]} and {k})"
            )
        rows_of[item.test] = k
        throws.append(item)
    return throws


def _throw_rows(path: Path) -> list:
    """The rows (CSV, as dicts of strings) or items (YAML) of a throws file, not empty."""
    import yaml

    suffix = path.suffix.lower()
    if suffix not in (".csv", ".yaml", ".yml"):
        raise ValueError(f"{path}: throws must be in a .csv or .yaml file")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise ValueError(f"{path}: cannot read the throws file ({e.strerror or e})") from None
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text file (UTF-8)") from None
    if suffix == ".csv":
        rows = _csv_rows(path, text)
    else:
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as e:
            mark = getattr(e, "problem_mark", None)
            where = f" at line {mark.line + 1}" if mark is not None else ""
            problem = getattr(e, "problem", None) or type(e).__name__
            raise ValueError(f"{path}: not valid YAML{where} ({problem})") from None
        rows = data
        if isinstance(data, dict):
            extra = sorted(map(str, set(data) - {"throws"}))
            if extra:
                raise ValueError(
                    f"{path}: unknown top-level keys {extra} (a file is a list of "
                    "throws, or has them under 'throws')"
                )
            rows = data.get("throws")
    if not isinstance(rows, list) or not rows:
        raise ValueError(f"{path}: no throws found (a list of rows with x, h or px..vz)")
    return rows


def _csv_rows(path: Path, text: str) -> list[dict]:
    """The data rows of a CSV throws file as dicts (a short row lacks its last keys)."""
    try:
        records = [r for r in csv.reader(text.splitlines()) if r]  # blank lines are nothing
    except csv.Error as e:
        raise ValueError(f"{path}: not a valid CSV file ({e})") from None
    if not records:
        return []
    header, body = records[0], records[1:]
    _check_keys(path, header, "columns")
    twice = sorted({name for name in header if header.count(name) > 1})
    if twice:
        raise ValueError(f"{path}: columns {twice} appear more than once in the header")
    for k, cells in enumerate(body, start=1):
        if len(cells) > len(header):
            raise ValueError(
                f"{path}: row {k} has {len(cells)} cells, more than the header's "
                f"{len(header)} columns (extra: {cells[len(header) :]})"
            )
    return [dict(zip(header, cells)) for cells in body]


def _check_keys(path: Path, names, what: str, row: int | None = None) -> None:
    """ValueError naming the names that are not THROW_COLUMNS, and the allowed ones."""
    unknown = [str(n) for n in names if n not in THROW_COLUMNS]
    if unknown:
        where = f"row {row} has unknown {what}" if row else f"unknown {what}"
        raise ValueError(f"{path}: {where} {unknown} (allowed: {', '.join(THROW_COLUMNS)})")


def _test_number(value, default: int) -> int:
    """A row's test number: `value` as a whole number >= 1, or `default` when it is empty."""
    if value is None or value == "":
        return default
    if isinstance(value, bool) or isinstance(value, float) and not value.is_integer():
        raise ValueError(f"test must be a whole number, got {value!r}")
    number = int(value) if isinstance(value, int | float) else int(str(value).strip())
    if number < 1:
        raise ValueError(f"test must be >= 1, got {value!r}")
    return number


def _throw_from_row(path: Path, k: int, row, speed: float, elevation_deg: float) -> BatchThrow:
    """Row k of a throws file as a BatchThrow; ValueError naming the row."""
    from catchbot.experiment import Throw

    if isinstance(row, dict):
        _check_keys(path, row, "keys", row=k)
    try:
        test = _test_number(row.get("test"), k)
        if row.get("x") not in (None, "") and row.get("h") not in (None, ""):
            throw = Throw.at_target(float(row["x"]), float(row["h"]), speed, elevation_deg)
        else:
            throw = Throw(
                [float(row[key]) for key in ("px", "py", "pz")],
                [float(row[key]) for key in ("vx", "vy", "vz")],
            )
    except (AttributeError, KeyError, TypeError, ValueError) as e:
        raise ValueError(
            f"{path}: row {k} must have x, h or px, py, pz, vx, vy, vz ({e})"
        ) from None
    return BatchThrow(test, throw)


# ---------------------------------------------------------------------------------------------
# The output folder: its results and its record of what they were made with.


def prepare_out_dir(out_dir: Path) -> Path:
    """out_dir, created if need be, once a file could be written in it; BatchError if not."""
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise BatchError(f"cannot create the output folder {out_dir} ({e.strerror or e})") from None
    try:
        with tempfile.NamedTemporaryFile(dir=out_dir, prefix=".catchbot-probe-"):
            pass
    except OSError as e:
        raise BatchError(
            f"cannot write in the output folder {out_dir} ({e.strerror or e})"
        ) from None
    return out_dir


def _write_atomically(path: Path, text: str) -> None:
    """path holds text, or (after a crash) what it held before: never a part of it."""
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="", encoding="utf-8", errors="surrogateescape") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


@dataclasses.dataclass
class _Record:
    """A row of results.csv as read: its cells by column, its exact text, its first line."""

    row: dict
    text: str
    line: int

    @property
    def test(self) -> int:
        return int(self.row["test"])


@dataclasses.dataclass
class _Scan:
    """results.csv read line by line: its header, its intact rows and what was damaged."""

    header_text: str = ""
    header: list = dataclasses.field(default_factory=list)
    records: list = dataclasses.field(default_factory=list)  # _Record, in file order
    damaged: list = dataclasses.field(default_factory=list)  # (line, why)

    def drop(self, keep) -> list:
        """Keep only the records for which keep(record) is true; returns the others."""
        dropped = [r for r in self.records if not keep(r)]
        self.records = [r for r in self.records if keep(r)]
        return dropped

    def text(self) -> str:
        return self.header_text + "".join(r.text for r in self.records)


def _lines(text: str) -> list[str]:
    """text cut after each newline (the last piece has none if the text does not end in one)."""
    parts = text.split("\n")
    return [p + "\n" for p in parts[:-1]] + ([parts[-1]] if parts[-1] else [])


def _scan(path: Path) -> _Scan:
    """Every row of results.csv that is whole: its newline at the end (a kill can tear the last
    one), as many fields as the header, a test number (a whole number) not seen before."""
    scan = _Scan()
    if not path.exists():
        return scan
    with path.open(newline="", encoding="utf-8", errors="surrogateescape") as f:
        lines = _lines(f.read())
    if not lines:
        return scan
    scan.header = next(csv.reader(lines[:1]))
    if not lines[0].endswith("\n") or "test" not in scan.header:
        scan.header = []
        scan.damaged = [(1, "no header (test, verdict, ...)")]
        return scan
    scan.header_text = lines[0]
    first_line = {}
    i = 1
    while i < len(lines):
        n, cells, why = _read_record(lines, i)
        if why is None:
            why = _why_damaged(cells, "".join(lines[i : i + n]), scan.header, first_line)
        if why is None:
            record = _Record(dict(zip(scan.header, cells)), "".join(lines[i : i + n]), i + 1)
            first_line[record.test] = record.line
            scan.records.append(record)
            i += n
        else:  # only its first line is dropped: what follows may be whole rows
            scan.damaged.append((i + 1, why))
            i += 1
    return scan


def _read_record(lines: list[str], i: int) -> tuple[int, list, str | None]:
    """The CSV record starting at lines[i]: how many lines it takes, its cells, and why it is
    damaged (None if it parses)."""
    reader = csv.reader(itertools.islice(lines, i, None), strict=True)
    try:
        cells = next(reader)
    except csv.Error as e:
        return 1, [], f"not CSV ({e})"
    return reader.line_num, cells, None


def _why_damaged(cells: list, text: str, header: list, first_line: dict) -> str | None:
    """Why a parsed record is not a whole row, or None."""
    if not text.endswith("\n"):
        return "a torn row (no newline at its end)"
    if not cells:
        return "an empty line"
    if len(cells) != len(header):
        return f"{len(cells)} fields, not {len(header)}"
    test = cells[header.index("test")]
    if not (test.isascii() and test.isdigit()):
        return f"test {test!r} is not a test number"
    if int(test) in first_line:
        return f"test {int(test)} again (first on line {first_line[int(test)]})"
    return None


def read_results(path: Path) -> list[dict]:
    """The whole rows of a results.csv (values as strings, as CSV keeps them); damaged lines
    are left out."""
    return [r.row for r in _scan(Path(path)).records]


def _throw_key(p, v, target) -> tuple:
    """A throw's initial state and target, exactly (repr of each float; nan equals nan)."""

    def exact(values):
        return None if values is None else tuple(repr(float(x)) for x in values)

    return exact(p), exact(v), exact(target)


def _throw_record(item: BatchThrow) -> dict:
    """A throw as throws.yaml keeps it."""
    t = item.throw
    return {
        "test": item.test,
        "p_WBall": [float(x) for x in t.p_WBall],
        "v_WBall": [float(x) for x in t.v_WBall],
        "target": None if t.target is None else [float(x) for x in t.target],
    }


def _row_key(row: dict) -> tuple | None:
    """The throw a results row was made with (None for a file without those columns)."""
    try:
        p = [row[f"p_WBall0_{i}"] for i in range(3)]
        v = [row[f"v_WBall0_{i}"] for i in range(3)]
        target = [row["target_x"], row["target_h"]]
        return _throw_key(p, v, None if "" in target else target)
    except (KeyError, ValueError):
        return None


def _row_record(record: _Record) -> dict:
    """The throw a results row was made with, as throws.yaml keeps it."""
    row = record.row
    target = [row["target_x"], row["target_h"]]
    return {
        "test": record.test,
        "p_WBall": [float(row[f"p_WBall0_{i}"]) for i in range(3)],
        "v_WBall": [float(row[f"v_WBall0_{i}"]) for i in range(3)],
        "target": None if "" in target else [float(x) for x in target],
    }


def _read_throws_record(out_dir: Path) -> dict[int, dict] | None:
    """throws.yaml by test number; None when the folder has none; BatchError if damaged."""
    import yaml

    path = out_dir / THROWS_FILE
    if not path.exists():
        return None
    try:
        items = yaml.safe_load(path.read_text(encoding="utf-8"))["throws"]
        record = {int(t["test"]): t for t in items}
        for t in record.values():
            _throw_key(t["p_WBall"], t["v_WBall"], t["target"])
    except (OSError, UnicodeDecodeError, yaml.YAMLError, KeyError, TypeError, ValueError) as e:
        raise BatchError(
            f"cannot resume in {out_dir}: its {THROWS_FILE} is damaged "
            f"({type(e).__name__}); {START_OVER}"
        ) from None
    return record


def _write_throws_record(out_dir: Path, record: dict[int, dict]) -> None:
    import yaml

    text = (
        "# The throws of this folder's batch (catchbot.batch); a resume checks its throws "
        "against these.\n"
        + yaml.safe_dump(
            {"throws": [record[k] for k in sorted(record)]},
            default_flow_style=None,
            sort_keys=False,
        )
    )
    _write_atomically(out_dir / THROWS_FILE, text)


START_OVER = "run without resume to start the folder over, or use another one"


def _flat(tree, prefix: str = "") -> dict:
    """A nested mapping as {"a.b.c": leaf}."""
    if not isinstance(tree, dict):
        return {prefix: tree}
    flat = {}
    for key, value in tree.items():
        flat.update(_flat(value, f"{prefix}.{key}" if prefix else str(key)))
    return flat


def _scenario_differs(out_dir: Path, scenario_yaml: str, has_rows: bool) -> str | None:
    """How out_dir's scenario.yaml differs from scenario_yaml (field by field), or that it has
    rows but no scenario.yaml; None if it does not."""
    import yaml

    path = out_dir / SCENARIO_FILE
    if not path.exists():
        return (
            f"it has results but no {SCENARIO_FILE}, so what they were made with is unknown"
            if has_rows
            else None
        )
    try:
        old = _flat(yaml.safe_load(path.read_text(encoding="utf-8")))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        return f"its {SCENARIO_FILE} is damaged ({type(e).__name__})"
    new = _flat(yaml.safe_load(scenario_yaml))
    differ = [
        f"{k} {old.get(k, '(none)')} -> {new.get(k, '(none)')}"
        for k in sorted(set(old) | set(new))
        if old.get(k, ...) != new.get(k, ...)
    ]
    if not differ:
        return None
    return (
        f"the scenario differs from the one its results were made with ({SCENARIO_FILE}): "
        + ", ".join(differ)
    )


def _short(tests: list[int], n: int = 8) -> str:
    shown = ", ".join(map(str, tests[:n]))
    return shown + (f" ... ({len(tests)} in all)" if len(tests) > n else "")


def _throws_differ(
    throws: list[BatchThrow], record: dict[int, dict] | None, scan: _Scan
) -> str | None:
    """Which throws have the test number of a recorded throw (in throws.yaml or in a row) but
    another initial state or target; None if none has."""
    recorded = {}
    for test, t in (record or {}).items():
        recorded.setdefault(test, set()).add(_throw_key(t["p_WBall"], t["v_WBall"], t["target"]))
    for r in scan.records:
        key = _row_key(r.row)
        if key is not None:
            recorded.setdefault(r.test, set()).add(key)
    differ = []
    for item in throws:
        key = _throw_key(item.throw.p_WBall, item.throw.v_WBall, item.throw.target)
        if item.test in recorded and recorded[item.test] != {key}:
            differ.append(item.test)
    if not differ:
        return None
    return (
        f"the throws differ from those it was made with: test {_short(differ)} has another "
        "initial state or target (another speed, elevation or throws file?)"
    )


def _resume(out_dir: Path, scenario_yaml: str, throws: list[BatchThrow]) -> list[dict]:
    """The rows to keep from out_dir/results.csv. Raises BatchError (before changing anything)
    when the folder was made with another scenario or other throws. Drops damaged and error
    rows, saying so on stderr, and rewrites the file atomically without them; adds the throws
    with new test numbers to throws.yaml (and writes scenario.yaml if the folder had none)."""
    path = out_dir / RESULTS_FILE
    scan = _scan(path)
    record = _read_throws_record(out_dir)
    differ = [
        why
        for why in (
            _scenario_differs(out_dir, scenario_yaml, bool(scan.records)),
            _throws_differ(throws, record, scan),
        )
        if why
    ]
    if differ:
        raise BatchError(f"cannot resume in {out_dir}: {'; '.join(differ)}; {START_OVER}")
    legacy = record is None
    if legacy:  # a folder of an older catchbot, without throws.yaml: its rows are its record
        record = {r.test: _row_record(r) for r in scan.records if _row_key(r.row) is not None}
    known = {t.test for t in throws} | set(record)
    for r in scan.drop(lambda r: r.test in known):
        scan.damaged.append((r.line, f"test {r.test} is not one of this batch's throws"))
    for line, why in sorted(scan.damaged):
        print(f"{path}: dropped line {line}: {why}", file=sys.stderr)
    # A throw whose simulation raised is run again (the cause may be gone); its row goes.
    errors = scan.drop(lambda r: r.row.get("verdict") != "error")
    if scan.damaged or errors:
        _write_atomically(path, scan.text() if scan.header else "")
    if not (out_dir / SCENARIO_FILE).exists():
        _write_atomically(out_dir / SCENARIO_FILE, scenario_yaml)
    added = {t.test: _throw_record(t) for t in throws if t.test not in record}
    if added or legacy:
        _write_throws_record(out_dir, record | added)
    return [r.row for r in scan.records]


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
            with self.path.open(newline="", encoding="utf-8") as f:
                fieldnames = next(csv.reader(f))
        self._file = self.path.open("a", newline="", encoding="utf-8")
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
    from catchbot.measurement import CatchResult
    from catchbot.metrics import PREDICTION_LEADS_S

    sample = {"test": 0, "target_x": 0.0, "target_h": 0.0}
    for field in dataclasses.fields(CatchResult):
        n = {
            "catch_point_m": 3,
            "ball_final_position_m": 3,
            "p_WBall0": 3,
            "v_WBall0": 3,
            "target": 2,
        }.get(field.name)
        if field.name.startswith("peak_torque"):
            n = 6  # the arm's joints
        sample[field.name] = [0.0] * n if n else 0
    sample["prediction_error_by_lead_mm"] = {f"{lead:g}": 0.0 for lead in PREDICTION_LEADS_S}
    sample["error"] = ""
    sample["traceback"] = ""
    return list(_flatten(sample))


# ---------------------------------------------------------------------------------------------
# Running.


def _row_start(item: BatchThrow) -> dict:
    row = {"test": item.test, "target_x": None, "target_h": None}
    if item.throw.target is not None:
        row["target_x"], row["target_h"] = item.throw.target
    return row


def run_one(scenario_yaml: str, item: BatchThrow) -> dict:
    """Simulate one throw (in a worker). Never raises: an error becomes a row with `error`."""
    throw = item.throw
    row = _row_start(item)
    try:
        from pydrake.common.yaml import yaml_load_typed

        from catchbot.experiment import run_catch
        from catchbot.scenario import Scenario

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


def _flatten(row: dict) -> dict:
    """Lists become `name_0, name_1, ...` columns, dicts `name_<key>` columns; None becomes an
    empty cell."""
    flat = {}
    for key, value in row.items():
        if isinstance(value, list | tuple):
            for i, v in enumerate(value):
                flat[f"{key}_{i}"] = v
        elif isinstance(value, dict):
            for k, v in value.items():
                flat[f"{key}_{k}"] = v
        else:
            flat[key] = value
    return flat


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
) -> list[dict]:
    """Run the throws, appending each row to out_dir/results.csv as it finishes.

    Throws that Throw.validate rejects are not simulated: each gets an invalid_throw row at
    once. With resume, throws whose test number is already in results.csv are not run again,
    except those recorded with an error, which are; BatchError when the folder's results
    were made with another scenario or other throws (see the module's docstring), or when
    out_dir cannot be written, before anything runs. Returns every row of the folder (earlier
    and new), in test order. `stats`, if given, gets "ran": the number of rows this call
    wrote."""
    from pydrake.common.yaml import yaml_dump_typed

    from catchbot.scenario import Scenario

    _check_unique(throws)
    out_dir = prepare_out_dir(out_dir)
    results_path = out_dir / RESULTS_FILE
    scenario_yaml = yaml_dump_typed(scenario, schema=Scenario)
    if resume:
        earlier = _resume(out_dir, scenario_yaml, throws)
    else:
        results_path.unlink(missing_ok=True)
        earlier = []
        _write_atomically(out_dir / SCENARIO_FILE, scenario_yaml)
        _write_throws_record(out_dir, {t.test: _throw_record(t) for t in throws})

    done = {int(r["test"]) for r in earlier}
    todo = [t for t in throws if t.test not in done]
    invalid = [row for row in (invalid_row(t, scenario) for t in todo) if row is not None]
    todo = [t for t in todo if t.test not in {row["test"] for row in invalid}]
    writer = ResultsWriter(results_path)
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
    try:
        for row in invalid:
            writer.write(row)
            ran += 1
        if todo:
            futures = {executor.submit(run_one, scenario_yaml, t): t for t in todo}
            try:
                for future in concurrent.futures.as_completed(futures):
                    row = future.result()
                    writer.write(row)
                    ran += 1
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
        if stats is not None:
            stats["ran"] = ran
    return sorted(read_results(results_path), key=lambda r: int(r["test"]))


__all__ = [
    "BatchError",
    "BatchThrow",
    "grid_throws",
    "prepare_out_dir",
    "read_results",
    "run_batch",
    "run_one",
    "throws_from_file",
]
