"""Table-driven cases: tests/system/cases/{valid,invalid}-*.{yaml,toml}.

Each invalid case declares every error it must produce in its leading comment::

    # expect: LINE:COL MESSAGE-SUBSTRING @ PATH
    #   hint: HINT-SUBSTRING            (optional, applies to the expect line above)

The test asserts line, column, path and the message (and hint) substrings, and that the
file produces no other error. Valid cases must produce no error at all.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sugarcoat.system.validate import validate_file
from tests.system.fakes import fake_registry

CASES = Path(__file__).parent / "cases"
_EXPECT = re.compile(r"^# expect: (\d+):(\d+) (.*?)(?: @ (\S+))?$")
_HINT = re.compile(r"^#\s+hint: (.*)$")
REGISTRY = fake_registry()


def _expectations(path: Path) -> list[dict[str, object]]:
    out: list[dict[str, object]] = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        m = _EXPECT.match(line)
        if m:
            out.append({"line": int(m[1]), "col": int(m[2]), "message": m[3],
                        "path": m[4] or "", "hint": None})
            continue
        h = _HINT.match(line)
        if h and out:
            out[-1]["hint"] = h[1]
    return out


INVALID = sorted(CASES.glob("invalid-*"))
VALID = sorted(CASES.glob("valid-*"))


def test_there_are_enough_cases() -> None:
    assert len(INVALID) >= 40
    assert any(p.suffix == ".toml" for p in INVALID)
    stages = {d.stage for p in INVALID for d in validate_file(p, REGISTRY).errors}
    assert {"parse", "schema", "references", "config", "types", "graph"} <= stages


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.name)
def test_invalid_case(path: Path) -> None:
    expected = _expectations(path)
    assert expected, f"{path.name} declares no '# expect:' line"
    result = validate_file(path, REGISTRY)
    assert result.model is None
    errors = result.errors
    unmatched = list(errors)
    for exp in expected:
        found = [d for d in unmatched if d.line == exp["line"] and d.col == exp["col"]
                 and d.path == exp["path"] and str(exp["message"]) in d.message
                 and (exp["hint"] is None or str(exp["hint"]) in (d.hint or ""))]
        assert found, f"missing {exp} in:\n" + "\n".join(d.to_text() for d in errors)
        unmatched.remove(found[0])
        assert found[0].file == str(path)
    assert not unmatched, "unexpected errors:\n" + "\n".join(d.to_text() for d in unmatched)


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.name)
def test_valid_case(path: Path) -> None:
    result = validate_file(path, REGISTRY)
    assert result.errors == [], "\n".join(d.to_text() for d in result.errors)
    assert result.model is not None
    assert result.model.name
