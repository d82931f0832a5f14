"""Throws at one catch point over a range of speeds and elevations: which the arm catches, and
why the others fail (the verdict, what touched the ball first, the planner's note).

Each throw is the thesis's (catchbot.ballistics.thesis_throw): thrown from the height of the
catch point, at the given speed and elevation, so that it crosses the catch plane there. The
throws run as one batch (catchbot.batch.run_batch), so a sweep is resumable like a grid."""

import dataclasses
from pathlib import Path

from catchbot.batch import BatchThrow, run_batch
from catchbot.experiment import Throw

#: The issue's study: the grid's centre, 25-65 deg, 4-7 m/s.
DEFAULT_ELEVATIONS_DEG = (25.0, 35.0, 45.0, 55.0, 65.0)
DEFAULT_SPEEDS_M_S = (4.0, 5.0, 6.0, 7.0)


@dataclasses.dataclass
class Sweep:
    """The rows of a sweep's batch, keyed by (elevation, speed)."""

    target: tuple[float, float]
    elevations_deg: list[float]
    speeds_m_s: list[float]
    rows: dict[tuple[float, float], dict]

    def caught(self) -> int:
        return sum(row.get("verdict") == "caught" for row in self.rows.values())

    def table(self) -> str:
        """Markdown: a row per elevation, a column per speed, each cell the verdict."""
        lines = [
            "| elevation \\ speed | " + " | ".join(f"{v:g} m/s" for v in self.speeds_m_s) + " |",
            "| --- |" + " --- |" * len(self.speeds_m_s),
        ]
        for e in self.elevations_deg:
            cells = [self.rows[(e, v)].get("verdict") or "error" for v in self.speeds_m_s]
            lines.append(f"| {e:g} deg | " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def explanations(self) -> list[str]:
        """A line for each throw not caught: what happened, from its measurements."""
        out = []
        for (e, v), row in sorted(self.rows.items()):
            if row.get("verdict") == "caught":
                continue
            why = [f"first touched by {row.get('first_touch') or 'nothing'}"]
            if row.get("arm_touch_s") not in (None, ""):
                why.append(f"the arm's links at {float(row['arm_touch_s']):.3f} s")
            if row.get("catch_orientation_shortfall_deg") not in (None, ""):
                why.append(
                    f"palm turned {float(row['catch_orientation_shortfall_deg']):.1f} deg "
                    "from facing the ball"
                )
            for key in ("note", "error"):
                if row.get(key):
                    why.append(str(row[key]))
            out.append(
                f"{e:g} deg, {v:g} m/s: {row.get('verdict') or 'error'} (" + "; ".join(why) + ")"
            )
        return out


def check_sweep(elevations_deg, speeds_m_s) -> None:
    """ValueError for an elevation or a speed given twice: its cells would be one throw run
    twice, and the table and the count would not say what ran."""
    for option, values in (("--elevations", elevations_deg), ("--speeds", speeds_m_s)):
        values = [float(v) for v in values]
        twice = sorted({v for v in values if values.count(v) > 1})
        if twice:
            raise ValueError(
                f"{option} repeats {' '.join(f'{v:g}' for v in twice)}: give each value once"
            )


def sweep_throws(target, elevations_deg, speeds_m_s) -> list:
    """BatchThrows: test k * len(speeds) + j + 1 for elevations[k], speeds[j]; ValueError for a
    value given twice (check_sweep)."""
    check_sweep(elevations_deg, speeds_m_s)
    return [
        BatchThrow(
            k * len(speeds_m_s) + j + 1,
            Throw.at_target(float(target[0]), float(target[1]), float(v), float(e)),
        )
        for k, e in enumerate(elevations_deg)
        for j, v in enumerate(speeds_m_s)
    ]


def run_sweep(
    scenario,
    target,
    out_dir: Path,
    elevations_deg=DEFAULT_ELEVATIONS_DEG,
    speeds_m_s=DEFAULT_SPEEDS_M_S,
    workers: int | None = None,
    resume: bool = False,
    executor=None,
    overwrite: bool = True,
) -> Sweep:
    """Run the sweep into out_dir (results.csv, sweep.md); ValueError for an impossible throw."""
    elevations, speeds = [float(e) for e in elevations_deg], [float(v) for v in speeds_m_s]
    throws = sweep_throws(target, elevations, speeds)
    rows = {
        int(r["test"]): r
        for r in run_batch(
            throws,
            scenario,
            Path(out_dir),
            executor=executor,
            workers=workers,
            resume=resume,
            progress=False,
            overwrite=overwrite,
        )
    }
    by_cell = {
        (e, v): rows[k * len(speeds) + j + 1]
        for k, e in enumerate(elevations)
        for j, v in enumerate(speeds)
    }
    sweep = Sweep((float(target[0]), float(target[1])), elevations, speeds, by_cell)
    text = sweep.table() + "\n\n" + "\n".join(f"- {line}" for line in sweep.explanations())
    (Path(out_dir) / "sweep.md").write_text(text.rstrip() + "\n")
    return sweep


__all__ = [
    "DEFAULT_ELEVATIONS_DEG",
    "DEFAULT_SPEEDS_M_S",
    "Sweep",
    "check_sweep",
    "run_sweep",
    "sweep_throws",
]
