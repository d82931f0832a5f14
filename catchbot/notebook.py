"""What every notebook in notebooks/ starts with: where its outputs go, whether it runs in quick
mode (CATCHBOT_NOTEBOOK_QUICK=1, as tests/test_notebooks.py runs them: the same steps on less
work), and figures and tables shown as PNG images and markdown, whatever the backend."""

import io
import os
from pathlib import Path
from typing import NamedTuple

import matplotlib

matplotlib.use("Agg")  # headless; show() displays the figures as PNG images
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from IPython.display import Image, Markdown, display  # noqa: E402


class NotebookSetup(NamedTuple):
    quick: bool  # quick mode: the same steps on less work
    out: Path  # the folder the notebook writes its files to
    repo: Path | None  # the catchbot checkout the notebook runs in (None: an installed package)


def find_repo(start: Path | None = None) -> Path | None:
    """The first folder at or above `start` (the working directory) with pyproject.toml and
    catchbot/, or None."""
    here = Path(start or Path.cwd()).resolve()
    for folder in (here, *here.parents):
        if (folder / "pyproject.toml").is_file() and (folder / "catchbot").is_dir():
            return folder
    return None


def setup(name: str) -> NotebookSetup:
    """The notebook `name`'s settings: quick mode from CATCHBOT_NOTEBOOK_QUICK, its outputs in
    CATCHBOT_NOTEBOOK_OUT (default catchbot_out/notebooks/ in the checkout, or in the working
    directory) / name, made."""
    quick = os.environ.get("CATCHBOT_NOTEBOOK_QUICK", "") not in ("", "0")
    repo = find_repo()
    root = repo or Path.cwd()
    out = Path(os.environ.get("CATCHBOT_NOTEBOOK_OUT") or root / "catchbot_out" / "notebooks")
    out = out / name
    out.mkdir(parents=True, exist_ok=True)
    np.set_printoptions(precision=4, suppress=True)
    print(f"quick mode {quick}\noutputs in {out}")
    return NotebookSetup(quick, out, repo)


def show(fig, dpi=90):
    """Display a matplotlib figure as a PNG (whatever the backend) and close it."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    display(Image(data=buffer.getvalue()))


def show_table(header, rows):
    """Display a markdown table of a header and rows of cells (formatted already or not)."""
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]
    display(Markdown("\n".join(lines)))
