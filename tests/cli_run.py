"""What the CLI tests share: catchbot.cli.main run in-process, and a strict JSON parse."""

import contextlib
import io
import json

from catchbot import cli


def run(argv):
    """(exit status, stdout, stderr) of catchbot.cli.main; argparse's errors exit by SystemExit."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = cli.main(argv)
        except SystemExit as e:
            status = e.code
    return status, out.getvalue(), err.getvalue()


def strict_json(text: str):
    """json.loads that refuses NaN and infinities (not JSON, though Python writes them)."""

    def refuse(name):
        raise ValueError(f"invalid JSON constant {name}")

    return json.loads(text, parse_constant=refuse)
