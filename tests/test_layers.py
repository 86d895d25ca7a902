"""The import rule of the house, read from the source (every import, inside functions too).

    engine     lorentz.geometry ← lorentz.field ← lorentz.train   (each imports only those before it)
    regimes    lorentz.spacetime, robotics.*                        import the engine (and drawing)
    drawing    lorentz.viz                                          imports the engine
    analysis   analysis.*                                           imports the engine, regimes, drawing
    commands   modules run as programs (a ``__main__`` block or ``__main__.py``), the command-line
               plumbing ``lorentz.cli``, the scan command ``lorentz.scan`` and the sweep command
               ``lorentz.sweep.*``: only commands import them.

No cycles; a regime imports no other regime (robotics.common is shared by both robot regimes).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("lorentz", "robotics", "analysis")
ENGINE = ("lorentz.geometry", "lorentz.field", "lorentz.train")
REGIMES = ("lorentz.spacetime", "robotics.planar2d", "robotics.manipulator6d")


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for p in (ROOT / pkg).rglob("*.py"):
            name = ".".join(p.relative_to(ROOT).with_suffix("").parts)
            out[name.removesuffix(".__init__")] = p
    return out


MODULES = _modules()


def _targets(name: str, path: Path, node) -> list[str]:
    if isinstance(node, ast.Import):
        found = [a.name for a in node.names]
    else:
        pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
        base = pkg.split(".")[: len(pkg.split(".")) - node.level + 1] if node.level else []
        mod = ".".join(base + ([node.module] if node.module else []))
        found = [mod] + [f"{mod}.{a.name}" for a in node.names]
    out = []
    for t in found:
        while t and t not in MODULES:
            t = t.rpartition(".")[0]
        if t and t != name and not name.startswith(t + "."):
            out.append(t)
    return out


def _graph() -> dict[str, set[str]]:
    g = {}
    for name, path in MODULES.items():
        tree = ast.parse(path.read_text())
        g[name] = {t for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))
                   for t in _targets(name, path, node)}
    return g


GRAPH = _graph()


def _is_command(name: str) -> bool:
    if name.endswith("__main__") or name in ("lorentz.cli", "lorentz.scan") or _within(name, ("lorentz.sweep",)):
        return True
    tree = ast.parse(MODULES[name].read_text())
    return any(isinstance(n, ast.If) and isinstance(n.test, ast.Compare) and isinstance(n.test.left, ast.Name)
               and n.test.left.id == "__name__" for n in tree.body)


def _within(name: str, prefixes) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def test_the_graph_sees_the_imports():
    # the reader itself: known edges must be there, lazy (in-function) imports included
    assert "lorentz.geometry.signature" in GRAPH["lorentz.field.metric_field"]
    assert "lorentz.train.regime" in GRAPH["lorentz.spacetime.plugin"]
    assert any(t.startswith("lorentz.") for t in GRAPH["analysis.horizon"])


def test_no_import_cycles():
    index, low, stack, on, cycles, counter = {}, {}, [], set(), [], [0]

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(GRAPH[v]):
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
                cycles.append(sorted(comp))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    assert cycles == []


@pytest.mark.parametrize("layer", range(len(ENGINE)))
def test_the_engine_imports_only_what_lies_below(layer):
    allowed = ENGINE[: layer + 1]
    bad = sorted((m, t) for m in GRAPH if _within(m, (ENGINE[layer],)) for t in GRAPH[m] if not _within(t, allowed))
    assert bad == []


def test_drawing_imports_no_regime_analysis_or_command():
    bad = sorted((m, t) for m in GRAPH if _within(m, ("lorentz.viz",)) for t in GRAPH[m]
                 if not _within(t, ENGINE + ("lorentz.viz",)))
    assert bad == []


def test_regimes_import_no_other_regime_no_analysis_and_no_command():
    bad = []
    for m in GRAPH:
        own = next((r for r in REGIMES if _within(m, (r,))), None)
        if own is None or _is_command(m):
            continue
        allowed = ENGINE + ("lorentz.viz", own) + (("robotics.common",) if own.startswith("robotics") else ())
        bad += [(m, t) for t in GRAPH[m] if not _within(t, allowed)]
    assert sorted(bad) == []


def test_only_commands_import_commands():
    commands = {m for m in GRAPH if _is_command(m)}
    bad = sorted((m, t) for m in GRAPH for t in GRAPH[m] if t in commands and m not in commands)
    assert bad == []
