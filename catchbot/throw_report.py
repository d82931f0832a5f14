"""The throws back of a batch (a grid or a rally run with Scenario.throw): the verdicts, the
landing errors' median and maximum, the release's speed and direction against the plan, the
ball's spin and the torques of each throw phase against the motors' limits, from the batch's
result rows (results.csv's, as strings). Written as throw_summary.json beside the batch's."""

import json
import statistics
from pathlib import Path

#: The throw's measurements summarised (CatchResult's names), with their units.
THROW_MEASURES = (
    ("throw_error_m", "m"),
    ("throw_direction_error_deg", "deg"),
    ("throw_spin_rad_s", "rad/s"),
    ("throw_torque_ratio_windup", "of the limit"),
    ("throw_torque_ratio_swing", "of the limit"),
    ("throw_torque_ratio_follow_through", "of the limit"),
)


def _number(row: dict, key: str) -> float | None:
    try:
        return float(row.get(key))
    except (TypeError, ValueError):
        return None


def throw_summary(rows: list[dict]) -> dict:
    """The summary of the rows' throws: verdict counts, and each measure's median and max over
    the rows that have it (None where none has), the release speed's error against the plan
    (fraction), and the largest peak |torque| / limit over whole runs."""
    verdicts: dict[str, int] = {}
    for r in rows:
        verdicts[r.get("verdict") or "error"] = verdicts.get(r.get("verdict") or "error", 0) + 1
    out: dict = {"throws": len(rows), "verdicts": verdicts}
    for key, _ in THROW_MEASURES:
        values = [v for v in (_number(r, key) for r in rows) if v is not None]
        out[key] = {
            "median": statistics.median(values) if values else None,
            "max": max(values) if values else None,
            "n": len(values),
        }
    speed = [
        _number(r, "throw_release_speed_m_s") / _number(r, "throw_planned_speed_m_s") - 1.0
        for r in rows
        if _number(r, "throw_release_speed_m_s") and _number(r, "throw_planned_speed_m_s")
    ]
    out["release_speed_error"] = {
        "median": statistics.median(speed) if speed else None,
        "min": min(speed) if speed else None,
        "max": max(speed) if speed else None,
    }
    peaks = [
        max(v for v in (_number(r, f"peak_torque_over_limit_{i}") for i in range(6)) if v)
        for r in rows
        if _number(r, "peak_torque_over_limit_0") is not None
    ]
    out["peak_torque_over_limit_max"] = max(peaks) if peaks else None
    out["missed"] = [
        {
            "test": r.get("test"),
            "verdict": r.get("verdict"),
            "throw_error_m": r.get("throw_error_m"),
            "note": r.get("throw_note") or r.get("note") or r.get("error"),
        }
        for r in rows
        if r.get("verdict") != "thrown"
    ]
    return out


def format_throw_summary(s: dict) -> str:
    """The summary as a few lines of text."""

    def cm(x):
        return f"{100 * x:.1f} cm" if x is not None else "-"

    def num(x, fmt=".2f"):
        return format(x, fmt) if x is not None else "-"

    e, spin = s["throw_error_m"], s["throw_spin_rad_s"]
    direction = s["throw_direction_error_deg"]
    speed = {k: (100 * v if v is not None else None) for k, v in s["release_speed_error"].items()}
    ratio = {k: s[f"throw_torque_ratio_{k}"]["max"] for k in ("windup", "swing", "follow_through")}
    verdicts = ", ".join(f"{k} {v}" for k, v in sorted(s["verdicts"].items()))
    lines = [
        f"throws back: {s['verdicts'].get('thrown', 0)} / {s['throws']} thrown ({verdicts})",
        f"  landing error: median {cm(e['median'])}, max {cm(e['max'])} (of {e['n']})",
        f"  release speed against the plan: median {num(speed['median'], '+.1f')} % "
        f"({num(speed['min'], '+.1f')} to {num(speed['max'], '+.1f')} %)",
        f"  release direction off the plan: median {num(direction['median'], '.1f')} deg, max "
        f"{num(direction['max'], '.1f')} deg; spin median {num(spin['median'], '.1f')} rad/s",
        f"  torque / limit, max: wind-up {num(ratio['windup'])}, swing {num(ratio['swing'])}, "
        f"follow-through {num(ratio['follow_through'])}; whole run "
        f"{num(s['peak_torque_over_limit_max'])}",
    ]
    for m in s["missed"]:
        lines.append(
            f"  test {m['test']}: {m['verdict']} ({m['throw_error_m'] or '-'} m) {m['note'] or ''}"
        )
    return "\n".join(lines)


def write_throw_summary(rows: list[dict], out: Path) -> dict:
    """throw_summary(rows), written to out/throw_summary.json; returned."""
    summary = throw_summary(rows)
    (Path(out) / "throw_summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


__all__ = ["format_throw_summary", "throw_summary", "write_throw_summary"]
