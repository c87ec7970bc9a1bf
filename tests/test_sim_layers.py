"""``sim/`` imports downward only: no module of ``snamo.sim`` imports, even lazily or for
type checking only, a module that imports it back (directly or through others)."""

from __future__ import annotations

import ast
from pathlib import Path

import snamo.sim

SIM = Path(snamo.sim.__file__).parent


def _module(path: Path) -> str:
    rel = path.relative_to(SIM.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return "snamo." + ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Every ``snamo.sim`` module ``path`` imports, anywhere in the file."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.startswith("snamo.sim"):
                out.add(node.module)
                out.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("snamo.sim"))
    return out


def _graph() -> dict[str, set[str]]:
    files = {_module(p): p for p in SIM.rglob("*.py")}
    graph = {m: {i for i in _imports(p) if i in files and i != m} for m, p in files.items()}
    # the package's own lazy re-exports (snamo/sim/__init__.py) are not an edge back
    graph.pop("snamo.sim", None)
    for deps in graph.values():
        deps.discard("snamo.sim")
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == 1:
                return stack[stack.index(n) :] + [n]
            if n not in state and (c := visit(n)) is not None:
                return c
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (c := visit(m)) is not None:
            return c
    return None


def test_sim_has_no_import_cycle() -> None:
    cycle = _cycle(_graph())
    assert cycle is None, " -> ".join(cycle or [])


def test_the_cycle_finder_sees_a_cycle() -> None:
    g = _graph()
    g["snamo.sim.validity"] = g["snamo.sim.validity"] | {"snamo.sim.simulator"}
    assert _cycle(g) is not None


def test_the_simulator_knows_nothing_of_several_robots() -> None:
    g = _graph()
    assert not any(
        d.startswith(("snamo.sim.multi", "snamo.sim.coordination"))
        for d in g["snamo.sim.simulator"]
    )
