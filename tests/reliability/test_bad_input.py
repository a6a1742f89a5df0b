"""Bad input: at least 500 invalid system files, YAML and TOML, each rejected cleanly.

Every file gives exit status 1 (2 where it cannot be read), at least one
``FILE:LINE:COL: error:`` line, no Python traceback, within a bounded time.
"""

from __future__ import annotations

import re
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest
from typer.testing import CliRunner

from tests.reliability.mutations import generate_cases, write_cases

CASES = generate_cases()
#: per file; the huge (12 MB) and many-errors files included
TIME_BOUND_S = 5.0


def test_there_are_enough_cases() -> None:
    counts = Counter(c.category for c in CASES)
    assert len(CASES) >= 500
    assert {c.suffix for c in CASES} == {".yaml", ".toml"}
    assert set(counts) >= {
        "syntax", "wrong-type", "unknown-key", "dangling-reference", "bad-condition",
        "deep-nesting", "huge", "binary-junk", "alias-bomb", "duplicate-key", "non-utf8",
    }


@pytest.fixture(scope="module")
def case_paths(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    return write_cases(tmp_path_factory.mktemp("bad-input"), CASES)


def _location_re(path: Path) -> re.Pattern[str]:
    return re.compile(rf"^{re.escape(str(path))}:\d+:\d+: error: .+", re.MULTILINE)


def test_every_bad_file_is_rejected_cleanly(case_paths: list[Path]) -> None:
    from sugarcoat.cli.app import app

    runner = CliRunner()
    failures: list[str] = []
    slowest = 0.0
    for path in case_paths:
        t0 = time.perf_counter()
        result = runner.invoke(app, ["validate", str(path)])
        elapsed = time.perf_counter() - t0
        slowest = max(slowest, elapsed)
        out = result.output
        problems = []
        if result.exit_code not in (1, 2):
            problems.append(f"exit {result.exit_code}")
        if result.exception is not None and not isinstance(result.exception, SystemExit):
            problems.append(f"raised {type(result.exception).__name__}: {result.exception}")
        if "Traceback" in out:
            problems.append("traceback in output")
        if not _location_re(path).search(out):
            problems.append("no FILE:LINE:COL error line")
        if elapsed > TIME_BOUND_S:
            problems.append(f"took {elapsed:.1f}s")
        if problems:
            failures.append(f"{path.name}: {', '.join(problems)}\n    {out[:300]!r}")
    assert failures == [], f"{len(failures)} of {len(case_paths)} cases:\n" + "\n".join(
        failures[:40]
    )


@pytest.mark.parametrize("index", [0, 61, 130, 250, 400, -1, -5, -12])
def test_real_process_prints_no_traceback(case_paths: list[Path], index: int) -> None:
    path = case_paths[index]
    sugar = Path(sys.executable).with_name("sugar")
    proc = subprocess.run(
        [str(sugar), "validate", str(path)], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode in (1, 2)
    assert "Traceback" not in proc.stdout + proc.stderr
    assert _location_re(path).search(proc.stdout + proc.stderr)
