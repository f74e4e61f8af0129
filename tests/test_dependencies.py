"""Every third-party module the package imports is declared in ``pyproject.toml``.

A module that arrives only as a dependency of another package works until
that package drops it; declaring it keeps a fresh install complete.
"""

import ast
import importlib.metadata
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "landlab_granularflow"


def imported_modules():
    """Top-level names of the modules that the package's files import."""
    names = set()
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names.add(node.module.split(".")[0])
    return names - set(sys.stdlib_module_names) - {PACKAGE.name}


def declared_distributions():
    """Normalised names of the distributions in the dependencies and the extras."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    requirements = list(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        requirements.extend(extra)
    names = set()
    for requirement in requirements:
        # "dask[distributed]" declares dask and, through its extra, distributed
        name, extras = re.match(r"([A-Za-z0-9_.-]+)(?:\[([^\]]*)\])?", requirement).groups()
        if name == project["name"]:  # "all": the package's own extras, listed already
            continue
        names.add(name)
        names.update(e.strip() for e in (extras or "").split(",") if e.strip())
    return {normalised(name) for name in names}


def normalised(name):
    return re.sub(r"[-_.]+", "-", name).lower()


def test_every_third_party_import_is_declared():
    distributions = importlib.metadata.packages_distributions()
    declared = declared_distributions()
    undeclared = {
        module: distributions.get(module, [module])
        for module in imported_modules()
        if not declared & {normalised(d) for d in distributions.get(module, [module])}
    }
    assert not undeclared, f"imported but not declared in pyproject.toml: {undeclared}"


def test_the_check_sees_the_imports():
    # the modules it must find, or the test above proves nothing
    assert {"numpy", "numba", "landlab", "xarray", "scipy", "shapefile"} <= imported_modules()
