"""A batch's output folder: its results (results.csv, appended row by row, crash-safe), its
record of what they were made with (scenario.yaml, throws.yaml), and the resume that keeps the
finished rows and refuses to mix in rows made with other settings."""

import csv
import dataclasses
import itertools
import os
import sys
import tempfile
from pathlib import Path

import yaml

from catchbot.batch.throws import BatchThrow
from catchbot.batch.verdicts import INVALID  # noqa: F401 - re-exported
from catchbot.measurement import CatchResult
from catchbot.metrics import PREDICTION_LEADS_S

RESULTS_FILE, SCENARIO_FILE, THROWS_FILE = "results.csv", "scenario.yaml", "throws.yaml"


class BatchError(ValueError):
    """A batch that cannot start as asked (its output folder, or a resume that would mix
    results); the message says why, on one line. Nothing has run."""


class BatchFailed(RuntimeError):
    """A batch that stopped part-way (a full disk, a worker process that died); the message
    says why and where the rows written before are kept, on one line."""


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


def write_atomically(path: Path, text: str) -> None:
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


def _throw_key(record: dict) -> tuple:
    """A throw as throws.yaml keeps it (_throw_record), exactly: its initial state, its target
    and where it is thrown back to (repr of each float; nan equals nan)."""

    def exact(values):
        return None if values is None else tuple(repr(float(x)) for x in values)

    required = (exact(record[name]) for name in ("p_WBall", "v_WBall", "target"))
    return (*required, exact(record.get("throw_to")))  # (KeyError for a record without one)


def _throw_record(item: BatchThrow) -> dict:
    """A throw as throws.yaml keeps it (throw_to only for a throw that has one)."""
    t = item.throw
    record = {
        "test": item.test,
        "p_WBall": [float(x) for x in t.p_WBall],
        "v_WBall": [float(x) for x in t.v_WBall],
        "target": None if t.target is None else [float(x) for x in t.target],
    }
    if t.throw_to is not None:
        record["throw_to"] = [float(x) for x in t.throw_to]
    return record


def _row_throw(row: dict, test: int) -> dict:
    """The throw a results row was made with, as throws.yaml keeps it (KeyError, ValueError for
    a row without those columns)."""

    def floats(names, optional=True):
        cells = [row[name] for name in names]
        return None if optional and "" in cells else [float(x) for x in cells]

    record = {
        "test": test,
        "p_WBall": floats([f"p_WBall0_{i}" for i in range(3)], optional=False),
        "v_WBall": floats([f"v_WBall0_{i}" for i in range(3)], optional=False),
        "target": floats(["target_x", "target_h"]),
    }
    throw_to = floats([f"throw_to_{i}" for i in range(3)]) if "throw_to_0" in row else None
    if throw_to is not None:
        record["throw_to"] = throw_to
    return record


def _row_key(row: dict) -> tuple | None:
    """The throw a results row was made with (None for a file without those columns)."""
    try:
        return _throw_key(_row_throw(row, 0))
    except (KeyError, ValueError):
        return None


def _row_record(record: _Record) -> dict:
    """The throw a results row was made with, as throws.yaml keeps it."""
    return _row_throw(record.row, record.test)


def _read_throws_record(out_dir: Path) -> dict[int, dict] | None:
    """throws.yaml by test number; None when the folder has none; BatchError if damaged."""
    path = out_dir / THROWS_FILE
    if not path.exists():
        return None
    try:
        items = yaml.safe_load(path.read_text(encoding="utf-8"))["throws"]
        record = {int(t["test"]): t for t in items}
        for t in record.values():
            _throw_key(t)
    except (OSError, UnicodeDecodeError, yaml.YAMLError, KeyError, TypeError, ValueError) as e:
        raise BatchError(
            f"cannot resume in {out_dir}: its {THROWS_FILE} is damaged "
            f"({type(e).__name__}); {START_OVER}"
        ) from None
    return record


def _write_throws_record(out_dir: Path, record: dict[int, dict]) -> None:
    text = (
        "# The throws of this folder's batch (catchbot.batch); a resume checks its throws "
        "against these.\n"
        + yaml.safe_dump(
            {"throws": [record[k] for k in sorted(record)]},
            default_flow_style=None,
            sort_keys=False,
        )
    )
    write_atomically(out_dir / THROWS_FILE, text)


START_OVER = "run with --overwrite (without --resume) to start the folder over, or use another one"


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
        recorded.setdefault(test, set()).add(_throw_key(t))
    for r in scan.records:
        key = _row_key(r.row)
        if key is not None:
            recorded.setdefault(r.test, set()).add(key)
    differ = []
    for item in throws:
        key = _throw_key(_throw_record(item))
        if item.test in recorded and recorded[item.test] != {key}:
            differ.append(item.test)
    if not differ:
        return None
    return (
        f"the throws differ from those it was made with: test {_short(differ)} has another "
        "initial state, target or throw-back target (another speed, elevation or throws file?)"
    )


#: The files that make a folder a batch's: a run without resume refuses such a folder unless
#: told to overwrite it.
RECORD_FILES = (RESULTS_FILE, SCENARIO_FILE, THROWS_FILE)


def check_fresh(out_dir: Path) -> None:
    """BatchError when out_dir already holds a batch (any of RECORD_FILES): a run that is not a
    resume must not replace it unless told to (overwrite)."""
    found = [name for name in RECORD_FILES if os.path.lexists(Path(out_dir) / name)]
    if found:
        raise BatchError(
            f"the output folder {out_dir} already holds a batch ({', '.join(found)}); give "
            "--resume to keep its results and run the rest, --overwrite to replace them, or "
            "another --out"
        )


def _check_header(out_dir: Path, scan: _Scan) -> None:
    """BatchError when results.csv's header is not this catchbot's columns (renamed, swapped,
    missing or extra): its cells could not be read by name."""
    expected = result_columns()
    if not scan.header or scan.header == expected:
        return
    k = next(
        (i for i, (a, b) in enumerate(zip(scan.header, expected)) if a != b),
        min(len(scan.header), len(expected)),
    )
    got = repr(scan.header[k]) if k < len(scan.header) else "nothing"
    want = repr(expected[k]) if k < len(expected) else "nothing"
    raise BatchError(
        f"cannot resume in {out_dir}: the header of its {RESULTS_FILE} is not this catchbot's "
        f"(column {k + 1} is {got}, expected {want}; {len(scan.header)} columns, expected "
        f"{len(expected)}), so its rows cannot be read by name; {START_OVER}"
    )


def _resume(out_dir: Path, scenario_yaml: str, throws: list[BatchThrow]) -> list[dict]:
    """The rows to keep from out_dir/results.csv. Raises BatchError (before changing anything)
    when the folder was made with another scenario or other throws. Drops damaged and error
    rows, saying so on stderr, and rewrites the file atomically without them; adds the throws
    with new test numbers to throws.yaml (and writes scenario.yaml if the folder had none)."""
    path = out_dir / RESULTS_FILE
    scan = _scan(path)
    _check_header(out_dir, scan)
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
        write_atomically(path, scan.text() if scan.header else "")
    if not (out_dir / SCENARIO_FILE).exists():
        write_atomically(out_dir / SCENARIO_FILE, scenario_yaml)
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
    sample = {"test": 0, "target_x": 0.0, "target_h": 0.0, "throw_to": [0.0] * 3}
    for field in dataclasses.fields(CatchResult):
        n = {
            "catch_point_m": 3,
            "ball_final_position_m": 3,
            "p_WBall0": 3,
            "v_WBall0": 3,
            "target": 2,
            "throw_landing_m": 3,
            "throw_target_m": 3,
            "throw_release_residual": 3,
        }.get(field.name)
        if field.name.startswith("peak_torque"):
            n = 6  # the arm's joints
        sample[field.name] = [0.0] * n if n else 0
    sample["prediction_error_by_lead_mm"] = {f"{lead:g}": 0.0 for lead in PREDICTION_LEADS_S}
    sample["error"] = ""
    sample["traceback"] = ""
    return list(_flatten(sample))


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
