"""The notebooks in notebooks/: jupytext percent scripts (notebooks/NN_name.py, the sources
people edit; no .ipynb is committed), each a valid notebook that runs top to bottom headless
(quick mode: CATCHBOT_NOTEBOOK_QUICK=1) on a kernel of this very Python."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import jupytext
import nbformat
import pytest

REPO = Path(__file__).resolve().parents[1]
NOTEBOOKS_DIR = REPO / "notebooks"
NOTEBOOKS = sorted(NOTEBOOKS_DIR.glob("*.py"))


def _ids(paths):
    return [p.stem for p in paths]


def test_the_notebooks_are_there():
    assert NOTEBOOKS, f"no notebooks/*.py in {NOTEBOOKS_DIR}"
    names = [p.name for p in NOTEBOOKS]
    assert all(re.fullmatch(r"\d\d_[a-z0-9_]+\.py", name) for name in names), names
    assert len({name[:2] for name in names}) == len(names), f"two notebooks share a number: {names}"


def test_no_ipynb_is_committed():
    """The .py files are the notebooks; an .ipynb made from one (jupytext --to ipynb, or
    Jupyter's paired copy) stays out of git, with its outputs."""
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("not a git checkout")
    tracked = subprocess.run(
        ["git", "ls-files", "notebooks/"], cwd=REPO, capture_output=True, text=True, check=True
    ).stdout.split()
    assert not [name for name in tracked if name.endswith(".ipynb")], tracked


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_is_a_percent_notebook(path):
    text = path.read_text(encoding="utf-8")
    assert text.startswith("# ---\n# jupyter:\n"), "no jupytext header"
    nb = jupytext.read(path)
    nbformat.validate(nb)
    assert nb.metadata.jupytext.text_representation.format_name == "percent"
    assert nb.metadata.kernelspec.name == "python3"
    assert nb.cells[0].cell_type == "markdown", "a notebook starts by saying what it shows"
    assert any(cell.cell_type == "code" for cell in nb.cells)
    # Every cell is marked: `# %%` code cells, `# %% [markdown]` markdown cells, nothing else.
    markers = [line for line in text.splitlines() if line.startswith("# %%")]
    assert set(markers) <= {"# %%", "# %% [markdown]"}, sorted(set(markers))
    assert len(markers) == len(nb.cells)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_is_as_jupytext_writes_it(path):
    """Saving the notebook from Jupyter (jupytext) gives back the same file, so that an edit in
    Jupyter shows in a diff as that edit alone. The header's jupytext version is left out."""

    def without_version(text):
        return re.sub(r"(?m)^#\s+jupytext_version: .*\n", "", text)

    text = path.read_text(encoding="utf-8")
    written = jupytext.writes(jupytext.read(path), fmt="py:percent")
    assert without_version(written) == without_version(text), (
        f"jupytext writes notebooks/{path.name} otherwise: run "
        f"`jupytext --to py:percent notebooks/{path.name}`, then `ruff format notebooks`"
    )


# ---------------------------------------------------------------------------------------------
# Execution.


@pytest.fixture(scope="module")
def python3_kernel(tmp_path_factory):
    """A `python3` kernelspec that runs this interpreter (sys.executable, the venv's python),
    first on JUPYTER_PATH, so that no user-wide or system kernelspec can take its place."""
    from ipykernel.kernelspec import install
    from jupyter_client.kernelspec import KernelSpecManager

    prefix = tmp_path_factory.mktemp("jupyter")
    install(kernel_name="python3", prefix=str(prefix))
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(
            "JUPYTER_PATH",
            os.pathsep.join(
                [str(prefix / "share" / "jupyter"), os.environ.get("JUPYTER_PATH", "")]
            ).rstrip(os.pathsep),
        )
        spec = KernelSpecManager().get_kernel_spec("python3")
        assert Path(spec.argv[0]) == Path(sys.executable), spec.argv
        yield spec


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_runs_headless(path, python3_kernel, tmp_path, monkeypatch):
    from nbclient import NotebookClient

    monkeypatch.setenv("CATCHBOT_NOTEBOOK_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("CATCHBOT_NOTEBOOK_OUT", str(tmp_path))
    nb = jupytext.read(path)
    # Which Python ran it: printed by one more cell at the end.
    nb.cells.append(nbformat.v4.new_code_cell("import sys; print(sys.executable)"))
    client = NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS_DIR)}}
    )
    start = time.perf_counter()
    client.execute()  # raises CellExecutionError, with the cell and its traceback
    print(f"{path.name}: {time.perf_counter() - start:.1f} s")

    outputs = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    assert any("image/png" in o.get("data", {}) for o in outputs), "no figure was shown"
    assert Path(outputs[-1]["text"].strip()) == Path(sys.executable)
