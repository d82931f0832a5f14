"""What several test modules share: the command line run in-process, a strict JSON parse, a
cut-short scenario and throw, and a study script of tools/studies loaded by its path."""

import contextlib
import importlib.util
import io
import json
from pathlib import Path

from catchbot import cli

#: Simulate only 0.05 s (a throw from 0.1 m in front of the plane reaches it in 0.033 s), the
#: arm's hold and move to the drop (and so the hand's release) 1 ms each.
QUICK = "{min_duration_s: 0.05, settle_time_s: 0.0, plan: {hold_s: 0.001, drop_duration_s: 0.001}}"


def run_cli(argv):
    """main(argv)'s exit status; argparse's own errors raise SystemExit."""
    try:
        return cli.main(argv)
    except SystemExit as e:
        return e.code


#: A ball 0.1 m in front of the catch plane, flying at it: `catch`'s arguments, QUICK set.
QUICK_POSITION = ["--ball-position", "0.2", "0.45", "0.14"]
QUICK_BALL = [*QUICK_POSITION, "--ball-velocity", "0", "-3", "0", "--set", QUICK]


def run(argv):
    """(exit status, stdout, stderr) of catchbot.cli.main; argparse's errors exit by SystemExit."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = run_cli(argv)
    return status, out.getvalue(), err.getvalue()


def strict_json(text: str):
    """json.loads that refuses NaN and infinities (not JSON, though Python writes them)."""

    def refuse(name):
        raise ValueError(f"invalid JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def load_study_tool(name: str):
    """tools/studies/NAME.py as a module (tools/ is not a package)."""
    path = Path(__file__).resolve().parents[1] / "tools" / "studies" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    return tool
