"""Where can the arm catch? Throws drawn from a stated distribution, each simulated in full
(catchbot.batch.run_batch: parallel, resumable, crash-safe, on a process pool or a dask
cluster), and maps of the catch rate over where the ball crosses the catch plane, over the
launch point, and over speed and elevation (catchbot region).

The distribution (ThrowDistribution): a launch point 2-4 m in front of the shoulder, up to 1 m
to either side, from the hip (0.5 m below the shoulder) to above the head (0.5 m above it); a
speed of 3-9 m/s; aimed (in a vacuum, on the low arc) at a point of the catch plane drawn from
a window larger than the arm's reach on every side, so that the edge of the region shows.
Throw i is drawn from numpy's generator seeded with (seed, i): the same seed gives the same
throws, and a larger map begins with a smaller one's throws. A draw whose speed cannot reach
its aim is drawn again, whole, so the aims thin out where few launch points reach them: at the
thesis's 5.2 m/s the aims 0.5-0.7 m above the shoulder are drawn about a fifth as often as
those 0.5-0.7 m below it (over 3-9 m/s, about 0.7 as often; tests/test_region.py), and a
1,000-throw map at that speed has many upper cells of under MIN_CELL_THROWS throws."""

import csv
import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from catchbot.ballistics import CATCH_PLANE_Y, GRAVITY, MAX_SPEED
from catchbot.batch import BatchThrow, is_caught
from catchbot.estimation import BallEstimate, FlightModel, predicted_crossing
from catchbot.experiment import Throw
from catchbot.losses import loss_summary
from catchbot.metrics import finite_or_none
from catchbot.plots import plot_region

CELL_M = 0.1  # m: the side of a map cell on the catch plane
MIN_CELL_THROWS = 5  # a cell's rate is reported from this many throws on
AREA_RATE = 0.95  # area_m2_at_95: the cells whose rate is at least this


@dataclasses.dataclass
class ThrowDistribution:
    """Ranges (min, max) of the uniform draws, in W (m, m/s): the launch point, the speed, and
    the aim point (x, h) on the catch plane y_W = 0.35 m."""

    launch_x_m: tuple[float, float] = (-1.0, 1.0)
    launch_y_m: tuple[float, float] = (2.0, 4.0)
    launch_z_m: tuple[float, float] = (-0.5, 0.5)
    speed_m_s: tuple[float, float] = (3.0, 9.0)
    aim_x_m: tuple[float, float] = (-0.5, 0.9)
    aim_h_m: tuple[float, float] = (-0.7, 0.7)

    def validate(self) -> None:
        for field in dataclasses.fields(self):
            low, high = getattr(self, field.name)
            if not (math.isfinite(low) and math.isfinite(high) and low <= high):
                raise ValueError(
                    f"{field.name} must be a finite range (min <= max), got {low}, {high}"
                )
        self.validate_speed("speed_m_s")
        if self.launch_y_m[0] <= CATCH_PLANE_Y:
            raise ValueError(
                f"launch_y_m must be in front of the catch plane (> "
                f"{CATCH_PLANE_Y} m), got {self.launch_y_m}"
            )

    def validate_speed(self, name: str) -> None:
        """ValueError, naming `name`, for speeds outside a throw's (0, MAX_SPEED] m/s: the
        bounds `catch --speed` and every throw have (catchbot.ballistics)."""
        low, high = self.speed_m_s
        if not (math.isfinite(low) and math.isfinite(high) and 0.0 < low <= high <= MAX_SPEED):
            raise ValueError(
                f"{name} must be speeds in (0, {MAX_SPEED:g}] m/s, min <= max (a throw's "
                f"bounds, as catch's --speed), got {low:g} {high:g}"
            )

    def draw(self, seed: int, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Throw i: (p0, v0, aim) with aim = (x, h) on the plane. A draw whose speed cannot
        reach its aim point is drawn again (from the same generator)."""
        rng = np.random.default_rng([int(seed), int(i)])
        for _ in range(1000):
            p0 = np.array(
                [
                    rng.uniform(*self.launch_x_m),
                    rng.uniform(*self.launch_y_m),
                    rng.uniform(*self.launch_z_m),
                ]
            )
            speed = rng.uniform(*self.speed_m_s)
            aim = np.array([rng.uniform(*self.aim_x_m), rng.uniform(*self.aim_h_m)])
            v0 = aimed_velocity(p0, np.array([aim[0], CATCH_PLANE_Y, aim[1]]), speed)
            if v0 is not None:
                return p0, v0, aim
        raise ValueError(
            f"no throw of the distribution reaches its aim point in 1000 draws (throw {i}): "
            f"speeds of {self.speed_m_s[0]:g}-{self.speed_m_s[1]:g} m/s cannot reach the catch "
            f"plane from {self.launch_y_m[0]:g}-{self.launch_y_m[1]:g} m"
        )


def aimed_velocity(p0, target, speed: float, g: float = GRAVITY) -> np.ndarray | None:
    """The launch velocity of the given speed whose vacuum parabola from p0 passes through
    target (m, W), on the low arc; None when the speed cannot reach it."""
    d = np.asarray(target, dtype=float) - np.asarray(p0, dtype=float)
    horizontal = math.hypot(d[0], d[1])
    v2 = speed * speed
    disc = v2 * v2 - g * (g * horizontal * horizontal + 2.0 * d[2] * v2)
    if disc < 0.0 or horizontal == 0.0:
        return None
    elevation = math.atan2(v2 - math.sqrt(disc), g * horizontal)
    direction = d[:2] / horizontal
    return speed * np.array(
        [
            math.cos(elevation) * direction[0],
            math.cos(elevation) * direction[1],
            math.sin(elevation),
        ]
    )


def region_throws(n: int, seed: int, distribution: ThrowDistribution = ThrowDistribution()):
    """n BatchThrows, test i + 1 for throw i of the distribution; their target is the aim."""
    out = []
    for i in range(n):
        p0, v0, aim = distribution.draw(seed, i)
        out.append(BatchThrow(i + 1, Throw(p0.tolist(), v0.tolist(), aim.tolist())))
    return out


def crossing(p0, v0, k: float) -> tuple[float, np.ndarray] | None:
    """(t s, p_W m) where the ball's flight (quadratic drag k 1/m, 0: a vacuum) crosses the
    catch plane, or None when it does not within 3 s."""
    est = BallEstimate(0.0, np.concatenate([p0, v0]).astype(float), np.zeros((6, 6)))
    try:
        t, p, _ = predicted_crossing(est, FlightModel(k=k), CATCH_PLANE_Y)
    except ValueError:
        return None
    return t, p


def region_rows(rows: list[dict], throws, k: float) -> list[dict]:
    """results.csv's rows with each throw's launch speed (m/s), elevation and azimuth (deg),
    and where it crosses the catch plane (the scenario's air: k, 1/m): region.csv's rows."""
    by_test = {t.test: t.throw for t in throws}
    out = []
    for row in rows:
        throw = by_test.get(int(row["test"]))
        extra = {}
        if throw is not None:
            p0, v0 = np.asarray(throw.p_WBall), np.asarray(throw.v_WBall)
            speed = float(np.linalg.norm(v0))
            extra = {
                "speed_m_s": speed,
                "elevation_deg": math.degrees(math.asin(v0[2] / speed)),
                "azimuth_deg": math.degrees(math.atan2(v0[0], -v0[1])),
                "launch_x_m": p0[0],
                "launch_y_m": p0[1],
                "launch_z_m": p0[2],
            }
            c = crossing(p0, v0, k)
            if c is not None:
                extra.update(cross_t_s=c[0], cross_x_m=c[1][0], cross_h_m=c[1][2])
        out.append({**row, **{key: f"{value:.6g}" for key, value in extra.items()}})
    return out


@dataclasses.dataclass
class RegionMap:
    """The catch rate in CELL_M cells of the catch plane, from region.csv's rows."""

    rows: list[dict]
    cell_m: float = CELL_M
    min_throws: int = MIN_CELL_THROWS

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """(crossing points (n, 2) x, h; caught (n,) bool) of the rows that cross the plane."""
        rows = [r for r in self.rows if r.get("cross_x_m") not in (None, "")]
        xy = np.array([[float(r["cross_x_m"]), float(r["cross_h_m"])] for r in rows])
        return xy.reshape(-1, 2), np.array([is_caught(r) for r in rows])

    def cells(self) -> dict[tuple[int, int], tuple[int, int]]:
        """(i, j) -> (throws, caught), cell (i, j) covering [i, i + 1) x [j, j + 1) cells."""
        xy, caught = self.points()
        out: dict[tuple[int, int], list[int]] = {}
        for (x, h), c in zip(xy, caught):
            key = (math.floor(x / self.cell_m), math.floor(h / self.cell_m))
            n = out.setdefault(key, [0, 0])
            n[0] += 1
            n[1] += int(c)
        return {k: (n, c) for k, (n, c) in out.items()}

    def area_m2(self, rate: float = AREA_RATE, too_few: bool = False) -> float:
        """m^2 of the cells with at least min_throws throws and a catch rate of at least rate;
        with too_few, of the cells with 1 to min_throws - 1 throws at that rate instead: how
        much more a denser map could add (a map is sparse where its throws cannot reach: at one
        speed, far from the launch and high)."""
        good = [
            k
            for k, (n, c) in self.cells().items()
            if (0 < n < self.min_throws if too_few else n >= self.min_throws) and c >= rate * n
        ]
        return round(len(good) * self.cell_m**2, 9)

    def summary(self, wall_time_s: float | None = None) -> dict:
        simulated = [r for r in self.rows if r.get("verdict") not in (None, "", "invalid_throw")]
        caught = sum(is_caught(r) for r in simulated)
        verdicts: dict[str, int] = {}
        for r in self.rows:
            verdict = r.get("verdict") or "error"
            verdicts[verdict] = verdicts.get(verdict, 0) + 1
        cells = self.cells()
        # Of the throws the arm could reach (planned for), the share caught, by 1 m/s of speed.
        by_speed: dict[str, list[int]] = {}
        for r in simulated:
            if r.get("verdict") == "unreachable" or r.get("speed_m_s") in (None, ""):
                continue
            low = math.floor(float(r["speed_m_s"]))
            n = by_speed.setdefault(f"{low}-{low + 1}", [0, 0])
            n[0] += 1
            n[1] += is_caught(r)
        return {
            "throws": len(self.rows),
            "simulated": len(simulated),
            "caught": caught,
            "catch_rate": caught / len(simulated) if simulated else math.nan,
            "area_m2_at_95": self.area_m2(),
            "area_m2_at_95_too_few_throws": self.area_m2(too_few=True),
            "cell_m": self.cell_m,
            "min_cell_throws": self.min_throws,
            "cells_reported": sum(n >= self.min_throws for n, _ in cells.values()),
            "verdicts": dict(sorted(verdicts.items())),
            "reached_catch_rate_by_speed_m_s": {
                key: {"throws": n, "catch_rate": c / n}
                for key, (n, c) in sorted(by_speed.items(), key=lambda kv: int(kv[0].split("-")[0]))
            },
            **self.losses(),
            "wall_time_s": wall_time_s,
        }

    def losses(self) -> dict:
        """The reached throws (every throw but unreachable and invalid_throw), the share caught
        and why the others were lost (catchbot.losses), overall and by 1 m/s of launch speed."""
        rows = [r for r in self.rows if r.get("speed_m_s") not in (None, "")]
        s = loss_summary(
            [r.get("verdict") or "" for r in rows],
            [r.get("loss_cause") or None for r in rows],
            [float(r["speed_m_s"]) for r in rows],
        )
        return {
            "reached": s["reached"],
            "reached_caught": s["reached_caught"],
            "reached_catch_rate": s["reached_catch_rate"],
            "losses_by_cause": s["losses_by_cause"],
            "losses_by_speed_m_s": s["by_speed"],
        }


def rerun_map(map_rows: list[dict], batch_rows: list[dict]) -> list[dict]:
    """A map with some of its throws run again (a `catchbot grid --throws` batch of them, say
    with another contact model): the map's rows, each throw the batch ran taking the batch's
    columns over the map's (the map keeps what a batch's table lacks: where the throw crossed
    the plane, its launch). ValueError when the batch has a throw the map has not."""
    tests = {r["test"] for r in map_rows}
    batch = {r["test"]: r for r in batch_rows}
    stray = sorted(set(batch) - tests, key=int)
    if stray:
        raise ValueError(
            f"the batch has {len(stray)} throws the map has not (tests "
            f"{', '.join(stray[:5])}{', ...' if len(stray) > 5 else ''})"
        )
    return [{**row, **batch.get(row["test"], {})} for row in map_rows]


def compare_maps(rows_a: list[dict], rows_b: list[dict]) -> dict:
    """Two maps' verdicts on the throws both have (by test number): each map's verdict counts
    and areas (RegionMap.area_m2, [a, b]) there, the throws only one caught, the verdict
    changes ("a -> b": count), and for each changed throw where b planned its catch
    (catch_point_m) and when, against the plane's crossing (s; negative: before it)."""
    a = {r["test"]: r for r in rows_a}
    b = {r["test"]: r for r in rows_b}
    common = sorted(set(a) & set(b), key=int)

    def verdicts(rows):
        out: dict[str, int] = {}
        for test in common:
            v = rows[test].get("verdict") or "error"
            out[v] = out.get(v, 0) + 1
        return dict(sorted(out.items()))

    changes: dict[str, int] = {}
    changed = []
    for test in common:
        va, vb = a[test].get("verdict") or "error", b[test].get("verdict") or "error"
        if va == vb:
            continue
        changes[f"{va} -> {vb}"] = changes.get(f"{va} -> {vb}", 0) + 1
        row = {"test": test, "a": va, "b": vb}
        rb = b[test]
        if rb.get("catch_point_m_1") not in (None, "") and rb.get("cross_t_s") not in (None, ""):
            row["b_catch_point_m"] = [round(float(rb[f"catch_point_m_{k}"]), 3) for k in range(3)]
            row["b_catch_after_plane_s"] = round(
                float(rb["catch_time_s"]) - float(rb["cross_t_s"]), 3
            )
        changed.append(row)
    caught_a = [t for t in common if is_caught(a[t])]
    caught_b = [t for t in common if is_caught(b[t])]
    both = sorted(set(caught_a) & set(caught_b), key=int)
    # No area for rows without the crossing (a batch's results.csv, not a map's region.csv).
    maps = [RegionMap([rows[t] for t in common]) for rows in (a, b)]
    maps = [m if len(m.points()[0]) else None for m in maps]
    return {
        "throws": len(common),
        "caught_a": len(caught_a),
        "caught_b": len(caught_b),
        "verdicts_a": verdicts(a),
        "verdicts_b": verdicts(b),
        "area_m2_at_95": [m and m.area_m2() for m in maps],
        "area_m2_at_95_too_few_throws": [m and m.area_m2(too_few=True) for m in maps],
        "only_a": sorted(set(caught_a) - set(caught_b), key=int),
        "only_b": sorted(set(caught_b) - set(caught_a), key=int),
        "changes": dict(sorted(changes.items())),
        "changed": changed,
        "medians_where_both_caught": {
            name: [_median(rows, both, name) for rows in (a, b)] for name in COMPARED_MEDIANS
        },
        # How far each verdict's palms were from facing the ball (deg): what drops a ball.
        "shortfall_deg_by_verdict": [
            {
                v: _median(
                    rows,
                    [t for t in common if rows[t].get("verdict") == v],
                    "catch_orientation_shortfall_deg",
                )
                for v in verdicts(rows)
            }
            for rows in (a, b)
        ],
    }


def compare_table(named_rows: dict) -> str:
    """A markdown table of several batches of the same throws ({name: rows}): each one's
    verdict counts on the throws all of them have, and the COMPARED_MEDIANS over the throws
    every one of them caught (so each column's medians are over the same throws)."""
    tables = {name: {r["test"]: r for r in rows} for name, rows in named_rows.items()}
    common = sorted(set.intersection(*(set(t) for t in tables.values())), key=int)
    all_caught = [t for t in common if all(is_caught(rows[t]) for rows in tables.values())]
    verdicts = sorted(
        {rows[t].get("verdict") or "error" for rows in tables.values() for t in common}
    )
    names = list(tables)
    lines = [
        f"| {len(common)} throws | " + " | ".join(names) + " |",
        "| --- |" + " --- |" * len(names),
    ]
    for verdict in verdicts:
        counts = [
            sum((rows[t].get("verdict") or "error") == verdict for t in common)
            for rows in tables.values()
        ]
        lines.append(f"| {verdict} | " + " | ".join(map(str, counts)) + " |")
    for name in COMPARED_MEDIANS:
        values = [_median(rows, all_caught, name) for rows in tables.values()]
        lines.append(
            f"| {name} (median, {len(all_caught)} caught by all) | "
            + " | ".join("-" if v is None else f"{v:.3g}" for v in values)
            + " |"
        )
    return "\n".join(lines)


#: What compare_maps sets side by side (medians over the throws both maps caught): the ball's
#: speed against the palm at the touch, its rebound, the tracking error and the largest joint's
#: peak torque in the 50 ms after the touch.
COMPARED_MEDIANS = (
    "impact_speed_m_s",
    "rebound_mm",
    "max_position_error_mm",
    "peak_torque_impact_nm",
)


def _median(rows: dict, tests: list, name: str) -> float | None:
    """The median over tests of a results column (a per-joint one: its largest joint), None
    where no row has it."""
    values = []
    for test in tests:
        row = rows[test]
        cells = (
            [row[name]] if name in row else [v for k, v in row.items() if k.startswith(name + "_")]
        )
        cells = [float(c) for c in cells if c not in (None, "")]
        if cells:
            values.append(max(cells))
    return round(float(np.median(values)), 3) if values else None


def write_region(
    rows: list[dict], out_dir: Path, wall_time_s: float | None = None, figures: bool = True
) -> dict:
    """region.csv, summary.json and (figures) the maps; returns the summary."""
    out_dir = Path(out_dir)
    columns = list(dict.fromkeys(key for row in rows for key in row))
    with (out_dir / "region.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)
    region = RegionMap(rows)
    summary = finite_or_none(region.summary(wall_time_s))  # strict JSON: null, not NaN
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1, allow_nan=False) + "\n")
    if figures:
        summary["figures"] = [p.name for p in plot_region(region, out_dir)]
    return summary


__all__ = [
    "AREA_RATE",
    "CELL_M",
    "MIN_CELL_THROWS",
    "RegionMap",
    "ThrowDistribution",
    "aimed_velocity",
    "compare_maps",
    "crossing",
    "region_rows",
    "region_throws",
    "write_region",
]
