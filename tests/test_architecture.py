"""The package's shape, read from its source: layers import only downwards, no import cycles,
argparse only in the command line, matplotlib only in the report layer, and size limits.

Every ``import`` counts, at module level or inside a function, because a cycle through a
function-level import is still a cycle a reader has to untangle.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "govjax"

# lower number = lower layer; a module may import from its own layer or any lower one, except
# that model and data (both at the bottom) know nothing of each other
LAYERS = {"model": 1, "data": 1, "sim": 2, "paper": 3, "analysis": 4, "report": 5, "cli": 6}
BASE = {"govjax._json", "govjax._xla", "govjax.defaults"}
MAX_MODULE_LINES = 700
MAX_FUNCTION_LINES = 100


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict:
    return {_module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


MODULES = _modules()


def _resolve(mod: str, path: Path, node: ast.ImportFrom) -> list:
    """Full names of the govjax modules an ``from ... import ...`` statement imports."""
    if node.level:
        pkg = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
        base = pkg[: len(pkg) - (node.level - 1)]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    if not target.startswith("govjax"):
        return []
    out = []
    for alias in node.names:
        sub = f"{target}.{alias.name}"
        out.append(sub if sub in MODULES else target)
    return out


def _imports(mod: str, path: Path):
    """(govjax modules imported, third-party top-level names imported)."""
    tree = ast.parse(path.read_text())
    inner, outer = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                (inner if a.name.startswith("govjax") else outer).add(
                    a.name if a.name.startswith("govjax") else a.name.split(".")[0])
        elif isinstance(node, ast.ImportFrom):
            got = _resolve(mod, path, node)
            if got:
                inner.update(got)
            elif not node.level and node.module:
                outer.add(node.module.split(".")[0])
    inner.discard(mod)
    return inner, outer


GRAPH = {m: _imports(m, p) for m, p in MODULES.items()}


def _layer(mod: str):
    parts = mod.split(".")
    if mod in BASE:
        return 0
    if len(parts) >= 2 and parts[1] in LAYERS:
        return LAYERS[parts[1]]
    return None  # the package's own __init__ (the public facade) and anything unclassified


def test_every_module_belongs_to_a_layer():
    loose = [m for m in MODULES if _layer(m) is None and m != "govjax"]
    assert not loose, f"modules outside every layer: {loose}"


def test_layers_import_only_downwards():
    bad = []
    for mod, (inner, _) in GRAPH.items():
        lm = _layer(mod)
        if lm is None:
            continue
        for dep in inner:
            ld = _layer(dep)
            if dep == "govjax":
                bad.append(f"{mod} imports the package facade govjax")
            elif ld is None:
                continue
            elif ld > lm:
                bad.append(f"{mod} (layer {lm}) imports {dep} (layer {ld})")
            elif ld == lm and ld == 1 and mod.split(".")[1] != dep.split(".")[1]:
                bad.append(f"{mod} imports {dep}: model and data know nothing of each other")
    assert not bad, "\n".join(bad)


def test_nothing_outside_the_command_line_imports_it():
    bad = [f"{m} imports {d}" for m, (inner, _) in GRAPH.items()
           if not m.startswith("govjax.cli") for d in inner if d.startswith("govjax.cli")]
    assert not bad, "\n".join(bad)


def test_no_import_cycles():
    # Tarjan's strongly connected components over the module graph
    index, low, stack, on, sccs = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in GRAPH.get(v, (set(),))[0]:
            if w not in MODULES:
                continue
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
                sccs.append(sorted(comp))

    for m in MODULES:
        if m not in index:
            visit(m)
    # a subpackage's __init__ re-exporting its own modules is not a cycle a reader must untangle
    real = [c for c in sccs if not all(m == c[0] or m.startswith(c[0] + ".") for m in c)
            or len(c) > 2]
    assert not real, f"import cycles: {real}"


@pytest.mark.parametrize("library,allowed", [("argparse", "govjax.cli"),
                                             ("matplotlib", "govjax.report")])
def test_library_confined_to_its_layer(library, allowed):
    bad = [m for m, (_, outer) in GRAPH.items() if library in outer and not m.startswith(allowed)]
    assert not bad, f"{library} imported outside {allowed}: {bad}"


@pytest.mark.parametrize("library", ["jax", "jaxlib", "numpy", "pandas", "optax", "scipy"])
def test_the_command_line_computes_nothing_itself(library):
    """cli/ is argparse -> Study -> call -> print: it imports none of the numerical libraries
    (every number comes from the library below it)."""
    bad = [m for m, (_, outer) in GRAPH.items() if m.startswith("govjax.cli") and library in outer]
    assert not bad, f"{library} imported by the command line: {bad}"


def test_size_limits():
    bad = []
    for mod, path in MODULES.items():
        text = path.read_text()
        n = len(text.splitlines())
        if n > MAX_MODULE_LINES:
            bad.append(f"{mod}: {n} lines (limit {MAX_MODULE_LINES})")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > MAX_FUNCTION_LINES:
                    bad.append(f"{mod}.{node.name}: {length} lines (limit {MAX_FUNCTION_LINES})")
    assert not bad, "\n".join(bad)


def test_the_checks_see_a_violation(tmp_path):
    """The graph reader finds function-level and relative imports (a check that sees nothing
    would pass anything)."""
    f = ROOT / "model" / "governor.py"
    inner, outer = GRAPH["govjax.model.governor"]
    assert "govjax.model.filters" in inner and "jax" in outer
    # a relative import inside a function of a sim module resolves to its target module
    src = "def f():\n    from ..analysis import pareto\n"
    node = ast.parse(src).body[0].body[0]
    assert _resolve("govjax.sim.engine", ROOT / "sim" / "engine.py", node) == \
        ["govjax.analysis.pareto"]
    assert f.exists()
