"""The layer order of docs/internals.md, checked on every import of the package.

Every ``import`` / ``from ... import`` is read with :mod:`ast` — module-level, inside
functions, under ``if TYPE_CHECKING:``, relative ones resolved — and mapped to its unit
(a subpackage or top-level module of ``sugarcoat``; ``cli`` is one too). An import of a
unit of a higher layer is a back edge; the units must also form no cycle. No exemptions.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = {"sugarcoat": ROOT / "sugarcoat", "sugarcoat.cli": ROOT / "cli"}

#: bottom first; a unit imports only units of its own layer or of the layers below
LAYERS: list[tuple[str, ...]] = [
    ("errors",),
    ("protocol", "limits", "logs", "_lazy", "testing"),
    ("config",),
    ("io",),
    ("core",),
    ("actions", "utils"),
    ("control",),
    ("launch",),
    ("system",),
    ("scenario", "ui"),
    ("cli",),
    ("demo",),  # nothing imports it: entry points, examples and tests do
    ("__init__",),  # the package itself: upstream's ``from ros_sugar import Launcher`` (lazy)
]
RANK = {unit: rank for rank, units in enumerate(LAYERS) for unit in units}


def _module_name(path: Path) -> tuple[str, bool]:
    for base, directory in PACKAGES.items():
        if directory in path.parents:
            parts = list(path.relative_to(directory).with_suffix("").parts)
            is_pkg = parts[-1] == "__init__"
            if is_pkg:
                parts = parts[:-1]
            return ".".join([base, *parts]), is_pkg
    raise ValueError(path)


def _unit(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "sugarcoat":
        return None
    return parts[1] if len(parts) > 1 else "__init__"


def _imported(node: ast.AST, module: str, is_pkg: bool) -> Iterator[str]:  # noqa: C901
    if isinstance(node, ast.Import):
        yield from (alias.name for alias in node.names)
    elif isinstance(node, ast.ImportFrom):
        if node.level:
            base = module.split(".") if is_pkg else module.split(".")[:-1]
            base = base[: len(base) - (node.level - 1)]
            full = ".".join([*base, *([node.module] if node.module else [])])
        else:
            full = node.module or ""
        if full != "sugarcoat":
            yield full
            return
        for alias in node.names:  # ``from sugarcoat import actions`` imports a unit
            sub = ROOT / "sugarcoat" / alias.name
            is_unit = sub.is_dir() or sub.with_suffix(".py").exists()
            yield f"sugarcoat.{alias.name}" if is_unit else "sugarcoat"
    elif isinstance(node, ast.Assign | ast.AnnAssign) and any(
            isinstance(t, ast.Name) and t.id == "_EXPORTS"
            for t in (node.targets if isinstance(node, ast.Assign) else [node.target])):
        # the lazy exports of a package (sugarcoat._lazy): imports made on first use
        if isinstance(node.value, ast.Dict):
            yield from (v.value for v in node.value.values
                        if isinstance(v, ast.Constant) and isinstance(v.value, str))


def edges() -> dict[tuple[str, str], list[str]]:
    """``{(importer unit, imported unit): ["file:line", ...]}`` of the whole package."""
    found: dict[tuple[str, str], list[str]] = {}
    for directory in PACKAGES.values():
        for path in sorted(directory.rglob("*.py")):
            module, is_pkg = _module_name(path)
            src = _unit(module)
            tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
            for node in ast.walk(tree):
                for target in _imported(node, module, is_pkg):
                    dst = _unit(target)
                    if dst is None or dst == src or (src == "__init__" and target == module):
                        continue
                    where = f"{path.relative_to(ROOT)}:{node.lineno}"
                    found.setdefault((src, dst), []).append(where)  # type: ignore[arg-type]
    return found


def test_every_unit_has_a_layer() -> None:
    units = {u for edge in edges() for u in edge}
    units |= {p.stem for p in (ROOT / "sugarcoat").iterdir()
              if p.suffix == ".py" or (p / "__init__.py").exists()}
    units.discard("__pycache__")
    assert sorted(units - set(RANK)) == [], "place every unit in LAYERS (and docs/internals.md)"


def test_no_back_edge() -> None:
    back = [f"{a} -> {b}: {', '.join(where)}" for (a, b), where in sorted(edges().items())
            if a in RANK and b in RANK and RANK[b] > RANK[a]]
    assert back == [], "imports against the layer order:\n" + "\n".join(back)


def test_no_cycle_between_units() -> None:
    graph: dict[str, set[str]] = {}
    for a, b in edges():
        graph.setdefault(a, set()).add(b)
    cycles: list[list[str]] = []
    state: dict[str, int] = {}

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append([*trail[trail.index(nxt):], nxt])
            elif nxt not in state:
                visit(nxt, [*trail, nxt])
        state[node] = 2

    for start in sorted(graph):
        if start not in state:
            visit(start, [start])
    assert cycles == [], "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("from sugarcoat.core import x", {"sugarcoat.core"}),
        ("def f():\n    from ..launch import y", {"sugarcoat.launch"}),
        ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import sugarcoat.io.topic",
         {"typing", "sugarcoat.io.topic"}),
        ("from sugarcoat import actions, SugarcoatError", {"sugarcoat", "sugarcoat.actions"}),
        ("_EXPORTS: dict[str, str] = {'Launcher': 'sugarcoat.launch.launcher'}",
         {"sugarcoat.launch.launcher"}),
        ("from . import sibling", {"sugarcoat.core"}),
    ],
)
def test_the_reader_sees_every_kind_of_import(source: str, expected: set[str]) -> None:
    """Function-level, TYPE_CHECKING and relative imports are all read (as if in core/x.py)."""
    seen = {t for node in ast.walk(ast.parse(source))
            for t in _imported(node, "sugarcoat.core.x", False)}
    assert seen == expected


def _before_and_after(setup: str, attempts: list[str], register: str, after: str
                      ) -> list[str]:
    """In a fresh interpreter: each attempt's refusal hint, then ``after`` printed once
    ``register`` (the higher layer) is imported."""
    code = (f"from sugarcoat.errors import SugarcoatError\n{setup}\n"
            f"for f in ({', '.join(f'lambda: {a}' for a in attempts)},):\n"
            "    try:\n        f()\n    except SugarcoatError as e:\n"
            "        print('refused:', e.hint)\n"
            f"import {register}\nprint({after})\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.splitlines()


def test_lower_layers_reach_higher_ones_only_through_registration() -> None:
    """io's condition sugar and core's action specs work once the layer above is imported,
    and say what to import before (no hidden import of a higher layer)."""
    hint = "refused: import sugarcoat.core (Event, Condition) before building conditions"
    assert _before_and_after(
        "from sugarcoat.io.topic import Topic\nt = Topic(name='/b', msg_type='Float32')",
        ["t.msg", "t | t"], "sugarcoat.core.condition",
        "type(t.msg.data < 20).__name__, type(t | (t.msg.data > 1)).__name__",
    ) == [hint, hint, "FieldCondition LogicCondition"]
    assert _before_and_after(
        "from sugarcoat.core.action import build_from_spec",
        ["build_from_spec('log', {'msg': 'x'})"], "sugarcoat.actions",
        "build_from_spec('log', {'msg': 'x'}).name",
    ) == ["refused: import sugarcoat.actions (its actions register themselves)", "log"]
