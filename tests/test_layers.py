"""The package's layers: every import (those inside functions included) goes from a module to one in
its own layer or below, and no two modules import each other through any chain.

The layers, lowest first (docs/architecture.md describes each module):

0. errors, version, the record of interrupting signals
1. geometry: spheres' profiles, the coaxial frame (numpy only)
2. scene: what the user describes; presets: what an accuracy target means; symmetry: mirror planes
3. io formats (config, results, snapshot) and the scene builders; the exact Young-Laplace solver
4. grids, the initial liquid and the energy model
5. kernels, the discrete problem
6. solvers (and the lattice calibration, which relaxes a drop)
7. analysis of a field
8. one equilibrium state: the relax loop of both grids (box growth, splits and merges of bodies), the
   (r, z) relaxation, the carry of a field, the volume of each body,
   the measured result
9. studies: sweeps, rupture location, the accuracy layer
10. the public calls (api), export, rendering, Surface Evolver, the parameter study
11. the command line and the package facade
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "phasefield"

LAYERS = [
    ["errors", "_version", "interrupts"],
    ["geometry", "lattice"],
    ["scene", "presets", "symmetry"],
    [
        "io",
        "io.config",
        "io.results",
        "io.snapshot",
        "builders",
        "exact",
        "exact.young_laplace",
        "exact.unequal",
        "exact.plate",
        "exact.drop",
    ],
    ["grid", "model", "initial"],
    ["kernels", "kernels.*", "discrete"],
    ["solvers", "solvers.*", "calibration"],
    ["analysis", "analysis.*"],
    ["axisymmetric", "relaxation", "remap", "body_volumes", "equilibrium"],
    ["studies", "studies.*"],
    ["api", "io.export", "render", "evolver", "study"],
    ["cli", "__main__", ""],
]


def _modules() -> dict[str, Path]:
    out = {}
    for f in PACKAGE.rglob("*.py"):
        parts = f.relative_to(PACKAGE).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = f
    return out


def _imports(name: str, path: Path, modules) -> set[str]:
    """The package modules that ``name`` imports anywhere in its source (relative or absolute)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".") if package else []
                base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            targets = [mod] + [f"{mod}.{a.name}" if mod else a.name for a in node.names]
        else:
            continue
        for t in targets:
            t = (
                t.removeprefix("phasefield.").removeprefix("phasefield")
                if t.startswith("phasefield")
                else (t if node.__class__ is ast.ImportFrom and node.level else None)
            )
            # the package itself (``from . import grid``) is not an edge: its submodule is
            if t and t in modules and t != name:
                found.add(t)
    return found


def _layer(name: str) -> int:
    for i, members in enumerate(LAYERS):
        for m in members:
            if name == m or (m.endswith(".*") and name.startswith(m[:-1])):
                return i
    raise AssertionError(f"phasefield.{name} is in no layer: add it to LAYERS (and docs/architecture.md)")


MODULES = _modules()
GRAPH = {m: _imports(m, f, MODULES) for m, f in MODULES.items()}


@pytest.mark.parametrize("name", sorted(MODULES))
def test_every_module_imports_only_its_layer_or_below(name):
    up = sorted(t for t in GRAPH[name] if _layer(t) > _layer(name))
    assert not up, f"phasefield.{name or '__init__'} (layer {_layer(name)}) imports from above: {up}"


def _cycles(graph) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle():
    assert _cycles(GRAPH) == []


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_the_import_walker_sees_imports_inside_functions():
    assert "studies.accuracy" in GRAPH["api"]
    assert "analysis.contact" in GRAPH["equilibrium"]  # imported on use, inside a function


def test_imports_inside_functions_say_why():
    """An import inside a function is there for start-up time (or to break nothing else): a comment on
    its line or the line above says so."""
    silent = []
    for path in MODULES.values():
        lines = path.read_text().splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for sub in ast.walk(node):
                if isinstance(sub, (ast.Import, ast.ImportFrom)):
                    k = sub.lineno - 1
                    # a block of imports (and the calls between them) shares one comment above it
                    j = k
                    while (
                        j > 0
                        and lines[j - 1].strip()
                        and not lines[j - 1].strip().startswith(("#", '"""'))
                        and lines[j - 1].startswith(lines[k][: len(lines[k]) - len(lines[k].lstrip())])
                        and lines[j - 1].strip().startswith(("import ", "from ", "matplotlib.use("))
                    ):
                        j -= 1
                    above = lines[j - 1].strip() if j else ""
                    if "#" not in lines[k] and not above.startswith("#"):
                        silent.append(f"{path.relative_to(PACKAGE.parent)}:{sub.lineno}: {lines[k].strip()}")
    assert not silent, "imports inside functions without a comment saying why:\n" + "\n".join(sorted(set(silent)))
