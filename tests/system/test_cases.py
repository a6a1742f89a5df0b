"""Table-driven cases: tests/system/cases/{valid,invalid}-*.{yaml,toml}.

Each invalid case declares every error it must produce in its leading comment::

    # expect: LINE:COL MESSAGE-SUBSTRING @ PATH
    # expect: FILE:LINE:COL MESSAGE-SUBSTRING @ PATH   (an error in another file of the case)
    #   hint: HINT-SUBSTRING            (optional, applies to the expect line above)
    # args: NAME:=VALUE ...             (optional: command-line arguments)
    # env: NAME=VALUE ...               (optional: the environment $(env) sees; else empty)

A multi-file case is a folder ``{valid,invalid}-NAME/`` whose entry file is ``main.yaml``
or ``main.toml`` (FILE is relative to the folder). The test asserts file, line, column,
path and the message (and hint) substrings, and that the file produces no other error.
Valid cases must produce no error at all.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sugarcoat.system.validate import validate_file
from tests.system.fakes import fake_registry

CASES = Path(__file__).parent / "cases"
_EXPECT = re.compile(r"^# expect: (?:([^\s:]+):)?(\d+):(\d+) (.*?)(?: @ (\S+))?$")
_ARGS = re.compile(r"^# args: (.*)$")
_ENV = re.compile(r"^# env: (.*)$")
_HINT = re.compile(r"^#\s+hint: (.*)$")
REGISTRY = fake_registry()


def _expectations(path: Path) -> list[dict[str, object]]:
    out: list[dict[str, object]] = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        m = _EXPECT.match(line)
        if m:
            file = str(path.parent / m[1]) if m[1] else str(path)
            out.append({"file": file, "line": int(m[2]), "col": int(m[3]),
                        "message": m[4], "path": m[5] or "", "hint": None})
            continue
        h = _HINT.match(line)
        if h and out:
            out[-1]["hint"] = h[1]
    return out


def _settings(path: Path) -> tuple[dict[str, str], dict[str, str]]:
    """The ``# args:`` and ``# env:`` of a case."""
    args: dict[str, str] = {}
    env: dict[str, str] = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        for pattern, into in ((_ARGS, args), (_ENV, env)):
            m = pattern.match(line)
            if m:
                for item in m[1].split():
                    name, _, value = item.partition(":=" if into is args else "=")
                    into[name] = value
    return args, env


def _entry(path: Path) -> Path:
    """The file to validate: the case itself, or a folder's main.yaml/main.toml."""
    if path.is_dir():
        return next(p for p in (path / "main.yaml", path / "main.toml") if p.exists())
    return path


def _validate(path: Path):  # noqa: ANN202
    args, env = _settings(path)
    return validate_file(path, REGISTRY, args=args, env=env)


INVALID = [_entry(p) for p in sorted(CASES.glob("invalid-*"))]
VALID = [_entry(p) for p in sorted(CASES.glob("valid-*"))]
_ID = lambda p: p.name if p.parent == CASES else f"{p.parent.name}/{p.name}"  # noqa: E731


def test_there_are_enough_cases() -> None:
    assert len(INVALID) >= 40
    assert any(p.suffix == ".toml" for p in INVALID)
    stages = {d.stage for p in INVALID for d in _validate(p).errors}
    assert {"parse", "expand", "schema", "references", "config", "types", "graph"} <= stages


@pytest.mark.parametrize("path", INVALID, ids=_ID)
def test_invalid_case(path: Path) -> None:
    expected = _expectations(path)
    assert expected, f"{path.name} declares no '# expect:' line"
    result = _validate(path)
    assert result.model is None
    errors = result.errors
    unmatched = list(errors)
    for exp in expected:
        found = [d for d in unmatched if d.file == exp["file"] and d.line == exp["line"]
                 and d.col == exp["col"]
                 and d.path == exp["path"] and str(exp["message"]) in d.message
                 and (exp["hint"] is None or str(exp["hint"]) in (d.hint or ""))]
        assert found, f"missing {exp} in:\n" + "\n".join(d.to_text() for d in errors)
        unmatched.remove(found[0])
    assert not unmatched, "unexpected errors:\n" + "\n".join(d.to_text() for d in unmatched)


@pytest.mark.parametrize("path", VALID, ids=_ID)
def test_valid_case(path: Path) -> None:
    result = _validate(path)
    assert result.errors == [], "\n".join(d.to_text() for d in result.errors)
    assert result.model is not None
    assert result.model.name
