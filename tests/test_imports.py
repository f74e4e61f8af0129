"""The package's modules import one way: no cycles, no private names of other modules.

Every import counts, at module level or inside a function: an import put
off into a function to break a cycle still ties the two modules together.
"""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "landlab_granularflow"
NAME = PACKAGE.name


def module_name(path):
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(path): path for path in PACKAGE.rglob("*.py")}


def resolve(module, node):
    """Absolute name of the module that an ``ImportFrom`` in ``module`` names."""
    if node.level == 0:
        return node.module
    is_package = MODULES[module].name == "__init__.py"
    base = module.split(".")[: len(module.split(".")) - node.level + is_package]
    return ".".join(base + ([node.module] if node.module else []))


def imports(module):
    """``(imported module, imported names)`` of each import of ``module`` in the package."""
    tree = ast.parse(MODULES[module].read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == NAME:
                    yield alias.name, ()
        elif isinstance(node, ast.ImportFrom):
            target = resolve(module, node)
            if target.split(".")[0] != NAME:
                continue
            for alias in node.names:
                submodule = f"{target}.{alias.name}"
                if submodule in MODULES:  # "from . import io": the module io
                    yield submodule, ()
                else:
                    yield target, (alias.name,)


def graph():
    return {module: {target for target, _ in imports(module)} for module in MODULES}


def cycles(edges):
    """The cycles of a directed graph, each as a list of nodes (one per cycle found)."""
    found, state = [], {}

    def visit(node, path):
        state[node] = "open"
        for target in sorted(edges.get(node, ())):
            if state.get(target) == "open":
                found.append(path[path.index(target) :] + [target])
            elif target not in state:
                visit(target, path + [target])
        state[node] = "done"

    for node in sorted(edges):
        if node not in state:
            visit(node, [node])
    return found


def test_cycles_are_found():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c", "a"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycle():
    assert cycles(graph()) == []


def test_no_private_name_of_another_module_is_imported():
    private = [
        (module, target, name)
        for module in MODULES
        for target, names in imports(module)
        for name in names
        if name.startswith("_") and not name.startswith("__") and target != module
    ]
    assert private == []
