"""Run every benchmark: ``python -m bench.run_all [--quick] [--only P1,P3a]``.

Each benchmark runs in its own process (``python -m bench.<module>``), one after the
other (2 shared cores: never two at once), with a timeout (its process group is killed
on expiry). Prints a summary. Exit status 1 only if a benchmark produced wrong results
(exit status 1, a crash, a timeout or no ``ratio:`` line) — missed goals never fail it.
Then ``python -m bench.report`` turns the saved results into docs/performance.md's table.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

__all__ = ["BENCHMARKS", "run_one", "main"]

BENCHMARKS = {
    "P1": "bench.p1_event_latency",
    "P2": "bench.p2_monitor_cost",
    "P3a": "bench.p3a_bringup_threads",
    "P3b": "bench.p3b_bringup_processes",
    "P4": "bench.p4_recovery",
    "P5": "bench.p5_validate",
    "P6": "bench.p6_idle_cpu",
    "P7": "bench.p7_large_messages",
}
ROOT = Path(__file__).resolve().parents[1]


def run_one(module: str, quick: bool, timeout: float, extra: list[str] | None = None
            ) -> tuple[int, str, float]:
    """(exit status, last output line, seconds); status -9 on timeout."""
    cmd = [sys.executable, "-m", module] + (["--quick"] if quick else []) + (extra or [])
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,  # noqa: S603
                            text=True, start_new_session=True)
    last = ""
    try:
        out, _ = proc.communicate(timeout=timeout)
        code = proc.returncode
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        code = -9
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    sys.stdout.write(out)
    sys.stdout.flush()
    lines = [ln for ln in out.splitlines() if ln.strip()]
    last = lines[-1] if lines else ""
    return code, last, time.monotonic() - t0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="every benchmark in quick mode")
    parser.add_argument("--only", default="", help="comma-separated ids (P1,P3a,...)")
    parser.add_argument("--no-save", action="store_true", help="do not write bench/results")
    args = parser.parse_args(argv)
    ids = [i.strip() for i in args.only.split(",") if i.strip()] or list(BENCHMARKS)
    unknown = [i for i in ids if i not in BENCHMARKS]
    if unknown:
        parser.error(f"unknown benchmark ids {unknown}; known: {list(BENCHMARKS)}")
    timeout = 90.0 if args.quick else 900.0
    rows, wrong = [], []
    for rid in ids:
        print(f"=== {rid}: python -m {BENCHMARKS[rid]}{' --quick' if args.quick else ''}",
              flush=True)
        code, last, secs = run_one(BENCHMARKS[rid], args.quick, timeout,
                                   ["--no-save"] if args.no_save else None)
        good = code == 0 and last.startswith("ratio:")
        if not good:
            wrong.append(rid)
        rows.append((rid, last if last.startswith("ratio:") else f"(no ratio; exit {code})",
                     secs, "ok" if good else ("TIMEOUT" if code == -9 else "WRONG RESULTS")))
    print("\n| id | ratio | seconds | results |\n|---|---|---|---|")
    for rid, ratio, secs, verdict in rows:
        print(f"| {rid} | {ratio.removeprefix('ratio: ')} | {secs:.1f} | {verdict} |")
    if wrong:
        print(f"wrong results: {', '.join(wrong)}")
    return 1 if wrong else 0


if __name__ == "__main__":
    raise SystemExit(main())
