"""The notebooks in notebooks/: committed without outputs, what tools/make_notebooks.py writes,
and each runs top to bottom headless (quick mode) on a kernel of this very Python."""

from __future__ import annotations

import importlib.util
import json
import os
import sys
import time
from pathlib import Path

import nbformat
import pytest

REPO = Path(__file__).resolve().parents[1]
NOTEBOOKS_DIR = REPO / "notebooks"
NOTEBOOKS = sorted(NOTEBOOKS_DIR.glob("*.ipynb"))


def _make_notebooks():
    """tools/make_notebooks.py as a module (tools/ is not a package)."""
    spec = importlib.util.spec_from_file_location(
        "make_notebooks", REPO / "tools" / "make_notebooks.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _ids(paths):
    return [p.stem for p in paths]


def test_every_generated_notebook_is_committed():
    assert sorted(p.name for p in NOTEBOOKS) == sorted(_make_notebooks().NOTEBOOKS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    assert nb.cells[0].cell_type == "markdown", "a notebook starts by saying what it shows"
    for k, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            assert cell.outputs == [], f"cell {k} has outputs"
            assert cell.execution_count is None, f"cell {k} has an execution count"
    assert nb.metadata.kernelspec.name == "python3"


def test_up_to_date_with_the_generator(tmp_path):
    make = _make_notebooks()
    make.write_notebooks(tmp_path)
    for name in make.NOTEBOOKS:
        committed = NOTEBOOKS_DIR / name
        assert committed.exists(), f"{name} is missing; run tools/make_notebooks.py"
        generated = json.loads((tmp_path / name).read_text(encoding="utf-8"))
        assert json.loads(committed.read_text(encoding="utf-8")) == generated, (
            f"notebooks/{name} differs from what tools/make_notebooks.py writes; re-run it"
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
    nb = nbformat.read(path, as_version=4)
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
