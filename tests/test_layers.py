"""The import contract: every module imports only from its own layer or the layers below.

The data path reads as a straight line, bottom to top (docs/architecture.md): the symbolic
layer, automata and their composition, kernels, the compiled engine, a run and its records,
analysis, and on top the file formats and the commands. The test reads every module's imports
(outside ``if TYPE_CHECKING:`` blocks, which are for annotations only) from its source.
"""

from __future__ import annotations

import ast
import pathlib

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parent.parent / "hybridrill"

LAYERS = (
    ("symbolic", ("errors", "interrupts", "reading", "symbolic", "guards.surfaces")),
    ("automata", ("automaton", "ports", "options", "modes", "graph", "compose", "components")),
    ("kernels", ("kernels",)),
    ("engine", ("engine", "guards")),
    ("run", ("simulate", "batch", "result", "trace", "signals")),
    ("analysis", ("analysis", "stability", "model", "testing", "units")),
    ("io", ("io", "sweep", "paper", "aarsnes2018", "plotting", "cli", "__main__", "")),
)
"""The layers, bottom first: each a name and the module prefixes in it (the longest prefix
decides: ``guards.surfaces`` is symbolic, the rest of ``guards`` is the engine's; ``""`` is the
package itself)."""


def layer(module: str) -> int:
    """The layer of ``hybridrill.<module>``."""
    best, where = -1, None
    for rank, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            hit = module == prefix or module.startswith(prefix + ".") or prefix == ""
            if hit and len(prefix) > best:
                best, where = len(prefix), rank
    assert where is not None, module
    return where


def modules() -> dict[str, pathlib.Path]:
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def imports(name: str, path: pathlib.Path) -> set[str]:
    """The ``hybridrill`` modules that module ``name`` imports at run time (relative to the
    package: ``engine.jit``)."""
    tree = ast.parse(path.read_text())
    skip = {
        id(child)
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
        for child in ast.walk(node)
    }
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    found = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = ".".join([*base, *([node.module] if node.module else [])])
            elif (node.module or "").startswith("hybridrill"):
                target = (node.module or "").removeprefix("hybridrill").lstrip(".")
            else:
                continue
            found.add(target)
            found.update(f"{target}.{a.name}".strip(".") for a in node.names)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("hybridrill"):
                    found.add(alias.name.removeprefix("hybridrill").lstrip("."))
    known = modules()
    return {m for m in found if m in known and m != name}


MODULES = modules()


@pytest.mark.parametrize("name", sorted(MODULES))
def test_a_module_imports_only_its_layer_and_below(name):
    own = layer(name)
    upward = sorted(
        f"{m} ({LAYERS[layer(m)][0]})" for m in imports(name, MODULES[name]) if layer(m) > own
    )
    assert not upward, f"hybridrill.{name} ({LAYERS[own][0]}) reaches up to: {upward}"


def test_the_contract_knows_every_module_and_bites(tmp_path):
    assert {layer(m) for m in MODULES} == set(range(len(LAYERS)))
    assert layer("guards.surfaces") < layer("kernels.definition") < layer("guards.events")
    assert layer("io.modelfile") == len(LAYERS) - 1
    # the reader finds an upward import, and skips one made for annotations only
    probe = tmp_path / "probe.py"
    probe.write_text("from ..simulate import simulate\n")
    assert imports("engine.probe", probe) == {"simulate", "simulate.simulate"} & set(MODULES)
    probe.write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..io import x\n"
    )
    assert imports("engine.probe", probe) == set()
