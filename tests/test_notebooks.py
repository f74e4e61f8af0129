"""The notebooks in ``notebooks/`` run without error, check what they compute, hold no outputs."""

import ast
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).parents[1] / "notebooks").glob("*.ipynb"))


def code_cells(path):
    return [c for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs(path):
    notebook = nbformat.read(path, as_version=4)
    NotebookClient(notebook, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute()


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_asserts_something(path):
    """A notebook without an ``assert`` passes whatever it computes."""
    asserts = sum(
        isinstance(node, ast.Assert)
        for cell in code_cells(path)
        for node in ast.walk(ast.parse(cell.source))
    )
    assert asserts > 0, f"{path.name} checks none of the numbers it computes"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_is_stored_without_outputs(path):
    stored = [i for i, c in enumerate(code_cells(path)) if c.outputs or c.execution_count]
    assert stored == [], f"{path.name}: code cells {stored} hold outputs"
