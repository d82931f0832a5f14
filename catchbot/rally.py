"""A rally: a simulated partner at the target throws, the arm catches and throws back, and the
partner's next throw starts from where the last one came down (catchbot rally).

The partner's hand is at the throw back's target (by default the grid's centre throw's launch
point, 3.1 m in front of the shoulder at 0.14 m); they "catch" a ball that comes down through
the hand's height within PARTNER_REACH_M of it. Each throw of theirs is drawn from numpy's
generator seeded with (seed, cycle): a speed uniform within speed_spread_m_s of the speed, an
aim uniform over the thesis's grid window on the catch plane (the middle of the arm's reach),
and the vacuum's low arc from their hand (catchbot.region.aimed_velocity). A cycle is kept up
when the arm catches the ball and the partner catches its throw back; the longest run of
cycles kept up is reported."""

import dataclasses

import numpy as np

from catchbot.ballistics import CATCH_PLANE_Y
from catchbot.batch import GRID_H, GRID_X
from catchbot.experiment import Throw, run_catch
from catchbot.region import aimed_velocity
from catchbot.scenario import Scenario

#: m: the partner catches a ball that comes down within this of their hand.
PARTNER_REACH_M = 0.3
#: m, W: the partner's hand: the grid's centre throw's launch point (5.2 m/s at 45 deg).
PARTNER_HAND_M = (0.2, 3.1064, 0.14)


@dataclasses.dataclass
class RallyCycle:
    """One cycle: the partner's throw and what became of it (m, m/s, W)."""

    cycle: int
    p_WBall0: list[float]
    speed_m_s: float
    aim: list[float]  # (x, h) on the catch plane
    verdict: str  # the arm's: thrown, throw_missed, or the catch's loss
    throw_error_m: float | None
    throw_landing_m: list[float] | None
    partner_caught: bool
    kept_up: bool
    wall_time_s: float


def partner_throw(seed: int, cycle: int, hand, speed: float, spread: float) -> tuple:
    """(p0, v0, aim, speed): the partner's throw of this cycle from hand (m, W)."""
    rng = np.random.default_rng([int(seed), int(cycle)])
    for _ in range(1000):
        s = rng.uniform(speed - spread, speed + spread)
        aim = np.array([rng.uniform(GRID_X[0], GRID_X[-1]), rng.uniform(GRID_H[0], GRID_H[-1])])
        v0 = aimed_velocity(hand, [aim[0], CATCH_PLANE_Y, aim[1]], s)
        if v0 is not None:
            return np.asarray(hand, dtype=float), v0, aim, s
    raise ValueError(f"the partner's throws of {speed:g} m/s cannot reach the catch plane")


def run_rally(
    scenario: Scenario,
    cycles: int,
    seed: int,
    speed: float = 5.2,
    spread: float = 0.2,
    hand=PARTNER_HAND_M,
    on_cycle=None,
    done=(),
) -> list[RallyCycle]:
    """cycles cycles of the rally (each a full catch and throw back to `hand`); on_cycle, if
    given, is called with the cycles so far after each one (to save them as they come). done:
    the first cycles of the same rally, already run (a resume): the rest follow as they would
    have (each partner throw is drawn from (seed, cycle) and starts where the last came down)."""
    s = dataclasses.replace(scenario)
    s.throw = dataclasses.replace(scenario.throw, enabled=True, target_m=list(map(float, hand)))
    s.validate()
    out = list(done)
    start = _next_start(out, hand)
    for cycle in range(len(out), cycles):
        p0, v0, aim, speed_k = partner_throw(seed, cycle, start, speed, spread)
        result = run_catch(s, Throw(p0.tolist(), v0.tolist(), aim.tolist())).result
        landing = result.throw_landing_m
        caught = landing is not None and float(np.linalg.norm(np.subtract(landing, hand))) <= (
            PARTNER_REACH_M
        )
        out.append(
            RallyCycle(
                cycle + 1,
                p0.tolist(),
                float(speed_k),
                aim.tolist(),
                result.verdict,
                result.throw_error_m,
                landing,
                caught,
                caught and result.caught,
                result.wall_time_s,
            )
        )
        start = _next_start(out, hand)
        if on_cycle is not None:
            on_cycle(list(out))
    return out


def _next_start(cycles: list[RallyCycle], hand) -> np.ndarray:
    """m, W: where the partner's next throw starts: where the last one came down (their hand,
    had it not, or before the first)."""
    landing = cycles[-1].throw_landing_m if cycles else None
    return np.array(landing, dtype=float) if landing is not None else np.asarray(hand, float)


def rally_record(
    seed: int, speed: float, cycles: list[RallyCycle], spread: float = 0.2, scenario: str = ""
) -> dict:
    """rally.json's content: the seed, the partner's speed and its spread (m/s), the scenario
    (YAML; what a resume must match), the longest run and every cycle."""
    return {
        "seed": seed,
        "speed_m_s": speed,
        "spread_m_s": spread,
        "scenario": scenario,
        "longest_run": longest_run(cycles),
        "cycles": [dataclasses.asdict(c) for c in cycles],
    }


def resumed_cycles(record: dict, seed: int, speed: float, spread: float, scenario: str):
    """The cycles of rally.json's record to resume from, as RallyCycles; ValueError naming what
    differs when the record is not of the same rally (seed, speed, spread, scenario)."""
    asked = {"seed": seed, "speed_m_s": speed, "spread_m_s": spread, "scenario": scenario}
    for key, value in asked.items():
        if key not in record:
            raise ValueError(f"its rally.json has no {key} (written before resumes were kept)")
        if record[key] != value:
            what = "the scenario" if key == "scenario" else f"{key} {record[key]!r}"
            shown = "" if key == "scenario" else f", not {value!r}"
            raise ValueError(f"its rally was run with {what}{shown}")
    try:
        return [RallyCycle(**c) for c in record["cycles"]]
    except (KeyError, TypeError) as e:
        raise ValueError(f"its rally.json's cycles are not a rally's ({e})") from None


def longest_run(cycles: list[RallyCycle]) -> int:
    """The most cycles in a row kept up (caught and thrown back into the partner's reach)."""
    best = run = 0
    for c in cycles:
        run = run + 1 if c.kept_up else 0
        best = max(best, run)
    return best


def format_rally(cycles: list[RallyCycle]) -> str:
    """A line per cycle; the cycles kept up, the longest run without a drop, the throws
    `thrown` and their landing errors' median and maximum."""
    lines = [
        "| cycle | from (m) | speed (m/s) | aim (x, h) | verdict | error (m) | partner |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in cycles:
        error = f"{c.throw_error_m:.3f}" if c.throw_error_m is not None else "-"
        lines.append(
            f"| {c.cycle} | ({', '.join(f'{v:.2f}' for v in c.p_WBall0)}) | {c.speed_m_s:.2f} | "
            f"({c.aim[0]:.2f}, {c.aim[1]:.2f}) | {c.verdict} | {error} | "
            f"{'caught' if c.partner_caught else 'dropped'} |"
        )
    kept = sum(c.kept_up for c in cycles)
    thrown = sum(c.verdict == "thrown" for c in cycles)
    errors = [c.throw_error_m for c in cycles if c.throw_error_m is not None]
    landing = (
        f"landing error median {100 * np.median(errors):.1f} cm, max {100 * max(errors):.1f} cm"
        if errors
        else "no throw came down"
    )
    lines.append("")
    lines.append(
        f"{kept} / {len(cycles)} cycles kept up; the longest run without a drop: "
        f"{longest_run(cycles)} cycles; {thrown} / {len(cycles)} thrown; {landing}"
    )
    return "\n".join(lines)


__all__ = [
    "PARTNER_HAND_M",
    "PARTNER_REACH_M",
    "RallyCycle",
    "format_rally",
    "longest_run",
    "partner_throw",
    "rally_record",
    "resumed_cycles",
    "run_rally",
]
