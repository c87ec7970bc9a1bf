"""Compiling never happens inside a plan: the warm-up covers every kernel and signature.

And the rules that make it so (:mod:`snamo.grid.kernels`): each kernel module is
self-contained (its compiled code reads only its own names: numba's cache cannot go
stale), lists every kernel with one signature (callees first), and the grid package
imports nothing above it (the warm-up lives in :mod:`snamo.sim.warmup`).
"""

from __future__ import annotations

import ast
import importlib
import json
import subprocess
import sys
import types
from pathlib import Path

import pytest
from numba.core.registry import CPUDispatcher

from snamo.grid.kernels import FAMILIES

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src" / "snamo"
PROBE = HERE / "signature_probe.py"


def _probe(*args: str) -> dict:
    p = subprocess.run(
        [sys.executable, str(PROBE), *args], capture_output=True, text=True, timeout=900
    )
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def _fill_the_cache() -> None:
    """Compile whatever the kernel cache lacks, in a process of its own: the probe's
    warm-up then loads from a fresh cache only the kernels Python calls, the usual case."""
    code = "from snamo.sim.warmup import warm_up; warm_up()"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr[-3000:]


def test_no_path_of_a_run_adds_a_signature_after_the_warm_up() -> None:
    _fill_the_cache()
    out = _probe()
    assert out["runs"] == 20 and out["whole"] == []
    assert out["added"] == {}, "compiled or loaded during the runs, after the warm-up: " + (
        json.dumps(out["added"], indent=1)
    )


def test_the_check_notices_a_kernel_left_out_of_the_warm_up() -> None:
    out = _probe("--first", "--drop", "bounds.window_min_at")
    assert list(out["added"]) == ["bounds.window_min_at"]


def test_the_check_notices_a_kernel_python_calls_left_unloaded() -> None:
    _fill_the_cache()
    out = _probe("--first", "--not-from-python", "bounds.window_min_at")
    assert out["whole"] == [] and list(out["added"]) == ["bounds.window_min_at"]


def _module(family: str) -> types.ModuleType:
    return importlib.import_module(f"snamo.grid.kernels.{family}")


def _kernels(mod: types.ModuleType) -> dict[str, CPUDispatcher]:
    return {k: v for k, v in vars(mod).items() if isinstance(v, CPUDispatcher)}


def _names(code: types.CodeType) -> set[str]:
    """Global (and attribute) names a function's code reads, nested code included."""
    out = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            out |= _names(c)
    return out


def test_every_kernel_module_is_a_family_the_warm_up_knows() -> None:
    """A kernel module left out of FAMILIES would be invisible to the warm-up (and to
    every check here): its kernels would compile inside the first plan that calls them."""
    modules = {p.stem for p in (SRC / "grid" / "kernels").glob("*.py")} - {"__init__"}
    assert modules == set(FAMILIES)


@pytest.mark.parametrize("family", FAMILIES)
def test_every_kernel_has_one_signature_listed_callees_first(family: str) -> None:
    mod = _module(family)
    kernels = _kernels(mod)
    assert list(mod.SIGNATURES) and set(mod.SIGNATURES) == set(kernels)
    order = list(mod.SIGNATURES)
    for i, name in enumerate(order):
        assert kernels[name].py_func.__module__ == mod.__name__
        callees = _names(kernels[name].py_func.__code__) & set(kernels)
        later = [c for c in callees if c != name and order.index(c) > i]
        assert not later, f"{family}.{name} calls {later}, listed after it in SIGNATURES"


@pytest.mark.parametrize("family", FAMILIES)
def test_kernel_modules_are_self_contained(family: str) -> None:
    mod = _module(family)
    tree = ast.parse(Path(mod.__file__).read_text(encoding="utf-8"))
    imported: set[str] = set()
    assigned: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            assert all(a.name in ("math", "numpy") for a in node.names), ast.dump(node)
            imported |= {a.asname or a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            assert node.module in ("__future__", "numba"), f"{family} imports {node.module}"
            imported |= {a.asname or a.name for a in node.names}
        elif isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for t in targets:
                assigned |= {n.id for n in ast.walk(t) if isinstance(n, ast.Name)}
        elif isinstance(node, ast.FunctionDef):
            assigned.add(node.name)
    for name, k in _kernels(mod).items():
        for g in _names(k.py_func.__code__) & set(vars(mod)):
            value = vars(mod)[g]
            if isinstance(value, types.ModuleType):
                assert value.__name__ in ("math", "numpy"), f"{family}.{name} reads {g}"
            elif isinstance(value, CPUDispatcher):
                assert value.py_func.__module__ == mod.__name__, f"{family}.{name} calls {g}"
            else:
                assert g in assigned and g not in imported, (
                    f"{family}.{name} reads {g}, which is not defined in its own module"
                )


def test_the_grid_package_imports_nothing_above_it() -> None:
    """grid is the bottom layer: its modules import only snamo.grid (the warm-up, which
    imports the kernels' users, lives above them, in snamo.sim.warmup)."""
    for path in sorted((SRC / "grid").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            mods = []
            if isinstance(node, ast.ImportFrom) and node.module:
                mods = [node.module]
            elif isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            for m in mods:
                if m.startswith("snamo"):
                    assert m.startswith("snamo.grid"), f"{path.relative_to(SRC)} imports {m}"


# ------------------------------------------------- what the warm-up loads from the cache


def _called_from_python() -> dict[str, set[str]]:
    """Per family, the kernels Python code calls: the module's own Python functions and
    every other module of snamo (``from snamo.grid.kernels.F import k``, and ``X.k``
    where ``X`` is the module ``F``), read from the sources."""
    out: dict[str, set[str]] = {}
    kernel_names: dict[str, set[str]] = {}
    for fam in FAMILIES:
        mod = _module(fam)
        kernel_names[fam] = set(_kernels(mod))
        out[fam] = set()
        for v in vars(mod).values():
            if isinstance(v, types.FunctionType) and v.__module__ == mod.__name__:
                out[fam] |= _names(v.__code__) & kernel_names[fam]
    prefix = "snamo.grid.kernels"
    for path in sorted(SRC.rglob("*.py")):
        if path.parent == SRC / "grid" / "kernels":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        aliases: dict[str, str] = {}  # local name -> family
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module == prefix:
                for a in node.names:
                    if a.name in FAMILIES:
                        aliases[a.asname or a.name] = a.name
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith(prefix + "."):
                fam = node.module.split(".")[-1]
                out[fam] |= {a.name for a in node.names} & kernel_names[fam]
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.startswith(prefix + ".") and a.asname:
                        aliases[a.asname] = a.name.split(".")[-1]
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Attribute)
                and isinstance(node.value, ast.Name)
                and node.value.id in aliases
            ):
                fam = aliases[node.value.id]
                if node.attr in kernel_names[fam]:
                    out[fam].add(node.attr)
    return out


def _entry_problems(listed: dict[str, tuple[str, ...]]) -> list[str]:
    """What is wrong with the families' ``CALLED_FROM_PYTHON`` lists ``listed``: a kernel
    Python calls that the warm-up would not load from a fresh cache, or a listed kernel
    that no kernel calls or that Python does not call."""
    from snamo.sim import warmup

    problems = []
    used = _called_from_python()
    for fam in FAMILIES:
        mod = _module(fam)
        kernels = _kernels(mod)
        called = set()
        for name, k in kernels.items():
            called |= (_names(k.py_func.__code__) & set(kernels)) - {name}
        entries = (set(kernels) - called) | set(listed.get(fam, ()))
        problems += [f"{fam}.{k}: called from Python, not loaded" for k in used[fam] - entries]
        for k in listed.get(fam, ()):
            if k not in called or k not in used[fam]:
                problems.append(f"{fam}.{k}: listed in CALLED_FROM_PYTHON needlessly")
        actual = set(getattr(mod, "CALLED_FROM_PYTHON", ()))
        assert {k for k, _, _ in warmup.entries(fam)} == (set(kernels) - called) | actual
    return problems


def test_the_warm_up_loads_every_kernel_python_calls() -> None:
    listed = {f: tuple(getattr(_module(f), "CALLED_FROM_PYTHON", ())) for f in FAMILIES}
    assert _entry_problems(listed) == []
    # the check notices a kernel left out of a list, and a needless one
    assert "window_min_at" in listed["bounds"]
    dropped = {**listed, "bounds": ()}
    assert _entry_problems(dropped) == ["bounds.window_min_at: called from Python, not loaded"]
    extra = {**listed, "search": ("_octile",)}
    assert _entry_problems(extra) == ["search._octile: listed in CALLED_FROM_PYTHON needlessly"]
