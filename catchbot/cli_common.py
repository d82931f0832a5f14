"""What the command line's commands share: its errors and exit statuses, its parser, the
options that make a scenario and a throw, and the checks of an output path."""

import argparse
import math
import re
from pathlib import Path

EXIT_CAUGHT, EXIT_NOT_CAUGHT, EXIT_USAGE = 0, 1, 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports a Ctrl-C
#: The longest error line: a longer one keeps its start and end (what was wrong, what is
#: allowed) and says how much of the middle (a huge value, echoed) was cut.
MAX_ERROR_CHARS = 400

#: The camera options' bounds in their own units: SensingConfig.validate's (m, Hz, s), which
#: tests/test_cli_options.py checks they equal.
CAMERA_BOUNDS = {
    "--noise-mm": ("noise_m", 1e-3, 0.0, 100.0, "mm"),
    "--sensor-rate": ("rate_hz", 1.0, 1.0, 1000.0, "Hz"),
    "--latency": ("latency_s", 1.0, 0.0, 0.5, "s"),
}


class UsageError(Exception):
    """A mistake in what the user asked for (exit 2; nothing was run)."""


class RunFailed(Exception):
    """A run that stopped part-way: a full disk, a worker process killed (exit 1); the message
    says what was kept."""


def one_line(message: str, limit: int = MAX_ERROR_CHARS) -> str:
    """message on one line, at most about `limit` characters: a longer one keeps its first and
    last parts, and says how many characters were cut between them."""
    text = " ".join(str(message).split())
    if len(text) <= limit:
        return text
    head, tail = (2 * limit) // 3, limit // 4
    cut = len(text) - head - tail
    return f"{text[:head]} ... ({cut} characters cut) ... {text[-tail:]}"


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block) and exit status 2, and negative numbers in
    any float notation as values (argparse alone takes `-4e0` or `-inf` for an option)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE
        )

    def error(self, message):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {one_line(message)}\n")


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


def _path(name):
    """An argparse type: a path, not empty (an empty one would mean the current folder)."""

    def parse(text):
        if not text.strip():
            raise argparse.ArgumentTypeError(f"{name} must be a path, got an empty one ({text!r})")
        return text

    return parse


def _add_scenario_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("simulation")
    g.add_argument(
        "--scenario",
        default="Defaults",
        help="a named scenario (catchbot/scenarios/scenarios.yaml); default Defaults",
    )
    g.add_argument(
        "--scenario-file",
        type=_path("--scenario-file"),
        help="a YAML file of named scenarios (each name once)",
    )
    g.add_argument(
        "--set",
        dest="overrides",
        metavar="YAML",
        action="append",
        help="YAML applied on top of the scenario, e.g. '{plan: {hold_s: 0.3}}'; several "
        "apply in turn; the flags below apply after them",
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
    g.add_argument(
        "--throw-to",
        nargs="+",
        metavar="X Y Z | launch",
        help="throw the caught ball back to (X, Y, Z) m in W, or to the throw's launch point "
        "(launch), instead of dropping it in the bin (Scenario.throw)",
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


def _check_camera_options(args) -> None:
    """UsageError for a camera option out of its bounds, in the option's own unit."""
    for option, (_, _, low, high, unit) in CAMERA_BOUNDS.items():
        value = getattr(args, option[2:].replace("-", "_"))
        if value is not None and not low <= value <= high:
            raise UsageError(
                f"{option} is {value:g} {unit}; it must be in [{low:g}, {high:g}] {unit}"
            )


def _scenario(args):
    """The scenario the options ask for: the named one, --set on top of it, then the flags;
    validated once, as it is final (a --set that only the flags make valid is accepted)."""
    import yaml

    from catchbot.scenario import apply_overrides, load_scenario

    _check_camera_options(args)
    try:
        scenario = load_scenario(args.scenario, args.scenario_file, validate=False)
        for overrides in args.overrides or ():
            scenario = apply_overrides(scenario, overrides)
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
    if getattr(args, "throw_to", None):
        scenario.throw.enabled = True
        scenario.throw.target_m = _throw_target(args.throw_to)
    try:
        scenario.validate()
    except ValueError as e:
        raise UsageError(f"bad scenario: {e}") from None
    return scenario


def _throw_target(values: list[str]) -> list[float]:
    """--throw-to's target: [] for "launch" (the launch point), else three finite numbers (m)."""
    if values == ["launch"]:
        return []
    try:
        target = [float(v) for v in values]
    except ValueError:
        target = []
    if len(target) != 3 or not all(math.isfinite(v) for v in target):
        raise UsageError(
            f"--throw-to takes 3 finite numbers X Y Z (m, in W) or 'launch', got "
            f"{' '.join(values)!r}"
        )
    return target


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


def _listed(values) -> str:
    return " ".join(f"{v:g}" for v in values)
