"""A batch's throws: the thesis's 30-throw grid (chapter 6), a finer grid over any window, or
any list from a CSV or YAML file."""

import csv
import dataclasses
from pathlib import Path

import numpy as np
import yaml

from catchbot.experiment import Throw
from catchbot.scenario import yaml_load_unique

GRID_X = (0.0, 0.1, 0.2, 0.3, 0.4)  # m, thesis Fig. 6.1 (x_W)
GRID_H = (0.0, 0.07, 0.14, 0.21, 0.28, 0.35)  # m (z_W)

RESULTS_FILE, SCENARIO_FILE, THROWS_FILE = "results.csv", "scenario.yaml", "throws.yaml"
#: The columns (CSV) or keys (YAML) a throws file may have.
THROW_COLUMNS = ("test", "x", "h", "px", "py", "pz", "vx", "vy", "vz")
TARGET_COLUMNS, STATE_COLUMNS = THROW_COLUMNS[1:3], THROW_COLUMNS[3:]
#: The most throws a batch's grid (or a region's draw) may have: checked before anything is
#: made (a million throws are about 12 CPU-days at the grid's 1 s a throw).
MAX_THROWS = 1_000_000


@dataclasses.dataclass
class BatchThrow:
    """One throw of a batch: its test number and the throw (catchbot.experiment.Throw)."""

    test: int
    throw: Throw


def grid_throws(
    xs=GRID_X, hs=GRID_H, speed: float = 5.2, elevation_deg: float = 45.0
) -> list[BatchThrow]:
    """The thesis's grid: test number 6 i + j + 1 for xs[i], hs[j] (Fig. 6.21), generalised to
    len(hs) heights per column."""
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
    """nx x nh evenly spaced targets over [x0, x1] x [h0, h1] (m); ValueError for fewer than
    1 x 1 or more than MAX_THROWS points (before anything is made)."""
    if nx < 1 or nh < 1:
        raise ValueError(f"the grid needs at least 1 x 1 points, got {nx} x {nh}")
    if nx * nh > MAX_THROWS:
        raise ValueError(
            f"the grid would have {nx} x {nh} = {nx * nh} throws; at most {MAX_THROWS} are "
            "allowed (--nx times --nh)"
        )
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
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".yaml", ".yml"):
        raise ValueError(f"{path}: throws must be in a .csv or .yaml file")
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark, as spreadsheets save
    except OSError as e:
        raise ValueError(f"{path}: cannot read the throws file ({e.strerror or e})") from None
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text file (UTF-8)") from None
    if suffix == ".csv":
        rows = _csv_rows(path, text)
    else:
        try:
            data = yaml_load_unique(text)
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
    if isinstance(row, dict):
        _check_keys(path, row, "keys", row=k)
    if isinstance(row, dict):
        given = [key for key in THROW_COLUMNS[1:] if row.get(key) not in (None, "")]
        if set(given) & set(TARGET_COLUMNS) and set(given) & set(STATE_COLUMNS):
            raise ValueError(
                f"{path}: row {k} has both a target ({', '.join(TARGET_COLUMNS)}) and a state "
                f"({', '.join(STATE_COLUMNS)}): {', '.join(given)}; give one or the other"
            )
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
