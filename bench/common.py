"""Shared helpers of the benchmarks: statistics, the ROS environment, result records.

Every benchmark measures its goal against a baseline run in the same invocation (these
machines are noisy: only ratios from one run count), prints a table and, as its last line,
``ratio: <value>``. Results are appended to ``bench/results/<id>.json``; ``python -m
bench.report`` turns the latest of each into the table of docs/performance.md.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import statistics
import sys
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "BenchResult",
    "Stats",
    "stats",
    "isolate_ros",
    "parse_args",
    "emit",
    "RESULTS_DIR",
]

RESULTS_DIR = Path(__file__).resolve().parent / "results"


@dataclass
class Stats:
    """Order statistics of one series of samples (seconds or any unit)."""

    n: int
    min: float
    median: float
    p99: float
    mean: float

    def scaled(self, k: float) -> Stats:
        return Stats(self.n, self.min * k, self.median * k, self.p99 * k, self.mean * k)


def _percentile(sorted_values: Sequence[float], q: float) -> float:
    if not sorted_values:
        return float("nan")
    k = (len(sorted_values) - 1) * q
    lo = int(k)
    hi = min(lo + 1, len(sorted_values) - 1)
    return sorted_values[lo] + (sorted_values[hi] - sorted_values[lo]) * (k - lo)


def stats(samples: Sequence[float]) -> Stats:
    """min / median / p99 / mean of ``samples``."""
    values = sorted(samples)
    return Stats(
        n=len(values),
        min=values[0] if values else float("nan"),
        median=statistics.median(values) if values else float("nan"),
        p99=_percentile(values, 0.99),
        mean=statistics.fmean(values) if values else float("nan"),
    )


@dataclass
class BenchResult:
    """One benchmark's outcome: what, baseline, ours, ratio, goal, met."""

    id: str
    what: str
    command: str
    unit: str
    ours: dict[str, float]
    baseline: dict[str, float] | None
    ratio: float
    goal: str
    met: bool
    correct: bool = True
    notes: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)
    date: str = field(
        default_factory=lambda: _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"))
    machine: str = field(
        default_factory=lambda: f"{platform.node()} {os.cpu_count()} cores, "
        f"Python {platform.python_version()}"
    )
    quick: bool = False


def isolate_ros() -> int:
    """Give this benchmark its own ROS domain (localhost only); returns the domain id."""
    from sugarcoat.testing import isolate_ros as _isolate

    return _isolate(os.path.join(tempfile.gettempdir(), "sugarcoat-bench-logs"))


def parse_args(description: str, argv: Sequence[str] | None = None,
               extra: Callable[[argparse.ArgumentParser], Any] | None = None
               ) -> argparse.Namespace:
    """``--quick`` (≤ 60 s, smoke mode) and ``--no-save``; ``extra(parser)`` adds a
    benchmark's own options."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true", help="short run (≤ 60 s), smoke mode")
    parser.add_argument("--no-save", action="store_true", help="do not write bench/results")
    if extra is not None:
        extra(parser)
    return parser.parse_args(argv)


def _fmt(d: dict[str, float] | None, unit: str) -> str:
    if not d:
        return "—"
    return f"median {d['median']:.4g} {unit}, p99 {d['p99']:.4g} {unit}"


def emit(result: BenchResult, *, save: bool = True) -> int:
    """Print the result (ratio as the last line), save it, and return the exit status.

    The status is 1 only when the run produced *wrong results* (missed events, components not
    ACTIVE: ``correct`` False), never for timing: CI runs the quick modes as smoke checks.
    """
    print(f"[{result.id}] {result.what}")
    print(f"  ours:     {_fmt(result.ours, result.unit)}")
    print(f"  baseline: {_fmt(result.baseline, result.unit)}")
    for note in result.notes:
        print(f"  note: {note}")
    print(f"  goal: {result.goal} -> {'met' if result.met else 'NOT met'}"
          f"{'' if result.correct else '  (WRONG RESULTS)'}")
    if save:
        RESULTS_DIR.mkdir(parents=True, exist_ok=True)
        suffix = "-quick" if result.quick else ""
        (RESULTS_DIR / f"{result.id}{suffix}.json").write_text(
            json.dumps(asdict(result), indent=2, sort_keys=True) + "\n"
        )
    print(f"ratio: {result.ratio:.3f}")
    sys.stdout.flush()
    return 0 if result.correct else 1


def as_dict(s: Stats, scale: float = 1.0) -> dict[str, float]:
    """A Stats as the plain dict stored in results (optionally scaled, e.g. s → ms)."""
    return {k: (v * scale if k != "n" else v) for k, v in asdict(s).items()}
