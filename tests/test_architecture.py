"""The import directions of docs/internals.md, checked.

- the declarative layer and the pure runtime modules import without rclpy;
- ``core`` never imports ``system`` or ``cli``; ``launch`` never imports ``system``/``cli``;
- nothing but entry points, examples and tests imports ``demo``;
- no module calls eval/exec/pickle or uses ``shell=True``.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "sugarcoat"
CLI = ROOT / "cli"

PURE_MODULES = [
    "sugarcoat",
    "sugarcoat.errors",
    "sugarcoat.config",
    "sugarcoat.io.supported_types",
    "sugarcoat.io.topic",
    "sugarcoat.io.qos",
    "sugarcoat.io.intra_process",
    "sugarcoat.io.shm_delivery",
    "sugarcoat.core.condition",
    "sugarcoat.system",
    "sugarcoat.system.validate",
    "sugarcoat.system.graph",
    "sugarcoat.protocol.events",
    "sugarcoat.protocol.lifecycle",
    "sugarcoat.protocol.health",
    "sugarcoat.core.formatting",
    "sugarcoat.control",
    "sugarcoat.control.names",
    "sugarcoat.control.records",
    "sugarcoat.control.lock",
    "sugarcoat.ui",
    "sugarcoat.ui.images",
    "sugarcoat.ui.server",
]


@pytest.mark.parametrize("module", PURE_MODULES)
def test_module_imports_without_rclpy(module: str) -> None:
    code = (
        f"import importlib, sys; importlib.import_module({module!r}); "
        "bad = sorted(m for m in sys.modules if m == 'rclpy' or m.startswith('rclpy.')); "
        "print(','.join(bad))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    assert out.stdout.strip() == "", f"{module} imported {out.stdout.strip()}"


def _imports_of(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def _modules(sub: str) -> list[Path]:
    return sorted((PACKAGE / sub).rglob("*.py"))


@pytest.mark.parametrize(
    ("layer", "forbidden"),
    [
        ("core", ("sugarcoat.system", "sugarcoat.cli", "sugarcoat.demo")),
        ("io", ("sugarcoat.system", "sugarcoat.cli", "sugarcoat.demo", "sugarcoat.launch")),
        ("config", ("sugarcoat.system", "sugarcoat.cli", "sugarcoat.demo", "sugarcoat.launch")),
        ("launch", ("sugarcoat.system", "sugarcoat.cli", "sugarcoat.demo")),
        ("control", ("sugarcoat.launch", "sugarcoat.system", "sugarcoat.cli", "sugarcoat.demo")),
        ("system", ("sugarcoat.cli", "sugarcoat.demo")),
        ("ui", ("sugarcoat.launch", "sugarcoat.cli", "sugarcoat.demo")),
    ],
)
def test_import_directions(layer: str, forbidden: tuple[str, ...]) -> None:
    offenders = []
    for path in _modules(layer):
        for name in _imports_of(path):
            if name.startswith(forbidden):
                offenders.append(f"{path.relative_to(ROOT)} imports {name}")
    assert offenders == []


def _all_sources() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py")) + sorted(CLI.rglob("*.py"))


def test_no_eval_exec_pickle_or_shell() -> None:
    offenders = []
    for path in _all_sources():
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call):
                func = node.func
                name = func.id if isinstance(func, ast.Name) else getattr(func, "attr", "")
                if isinstance(func, ast.Name) and name in {"eval", "exec", "compile"}:
                    offenders.append(f"{path.relative_to(ROOT)}:{node.lineno} calls {name}")
                for kw in node.keywords:
                    if kw.arg == "shell" and not (
                        isinstance(kw.value, ast.Constant) and kw.value.value is False
                    ):
                        offenders.append(f"{path.relative_to(ROOT)}:{node.lineno} shell=")
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                mods = (
                    [a.name for a in node.names]
                    if isinstance(node, ast.Import)
                    else [node.module or ""]
                )
                if any(m.split(".")[0] in {"pickle", "marshal", "shelve", "dill"} for m in mods):
                    offenders.append(f"{path.relative_to(ROOT)}:{node.lineno} imports pickle")
            if isinstance(node, ast.Attribute) and node.attr in {"load", "unsafe_load"}:
                base = node.value
                if isinstance(base, ast.Name) and base.id == "yaml":
                    offenders.append(f"{path.relative_to(ROOT)}:{node.lineno} yaml.{node.attr}")
    assert offenders == []


def test_modules_stay_small() -> None:
    """A module past ~500 lines needs a reason; past 650 it is a design smell we refuse."""
    big = [
        f"{p.relative_to(ROOT)} ({n} lines)"
        for p in _all_sources()
        if (n := len(p.read_text().splitlines())) > 650
    ]
    assert big == []
