"""P6: idle CPU of a 20-component system at rest.

20 ``demo.flaky`` components that never fail (1 Hz loop, 4 Hz status heartbeat), with the
Monitor, brought up by the Launcher, then left alone for the window (30 s; ``--quick``:
5 s) after a 1 s settle. Measured:

- threads mode (the goal): CPU time of this process over the window, in % of one core;
- processes mode (reported): CPU of the launcher process plus every component process
  (``/proc/<pid>/stat`` utime + stime), in % of one core, in total.

No baseline: the goal is absolute, ≤ 5 % of one core; the ratio printed is
CPU % (threads) / 5 %.

    python -m bench.p6_idle_cpu [--quick]
"""

from __future__ import annotations

import os
import time

from bench.common import BenchResult, emit, isolate_ros, parse_args

__all__ = ["main", "idle_cpu"]

N = 20
LIMIT = 5.0
_TICK = os.sysconf("SC_CLK_TCK")


def _proc_cpu(pid: int) -> float:
    """CPU seconds (user + system) of ``pid`` so far, 0 when gone."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / _TICK


def idle_cpu(multiprocessing: bool, window: float) -> tuple[float, float, bool, dict[str, str]]:
    """(total % of one core, launcher-process %, all ACTIVE?, states)."""
    from sugarcoat.launch import Launcher
    from sugarcoat.launch.description import ComponentSpec

    mode = "proc" if multiprocessing else "thr"
    specs = [ComponentSpec(name=f"p6_{mode}_{i}",
                           component_type="sugarcoat.demo.flaky:FlakyComponent",
                           config={"loop_rate": 1.0, "fail_after": 0.0})
             for i in range(N)]
    la = Launcher(activation_timeout=60.0, name=f"p6_{mode}")
    try:
        la.add_pkg(specs, multiprocessing=multiprocessing)
        la.start()
        time.sleep(1.0)  # settle after bring-up: not a synchronisation
        pids = [p for p in la.pids().values() if p and p != os.getpid()]
        c0 = time.process_time()
        k0 = sum(_proc_cpu(p) for p in pids)
        t0 = time.monotonic()
        time.sleep(window)  # the measurement window itself
        wall = time.monotonic() - t0
        own = (time.process_time() - c0) / wall * 100.0
        kids = (sum(_proc_cpu(p) for p in pids) - k0) / wall * 100.0
        states = {k: v.lifecycle_state for k, v in la.status().items()}
    finally:
        la.stop()
    ok = set(states.values()) == {"active"} and len(states) == N
    return own + kids, own, ok, states


def main(argv: list[str] | None = None) -> int:
    args = parse_args(__doc__ or "", argv)
    isolate_ros()
    window = 5.0 if args.quick else 30.0
    notes: list[str] = []
    thr, _, ok_t, st_t = idle_cpu(False, window)
    proc, own, ok_p, st_p = idle_cpu(True, window)
    if not ok_t:
        notes.append(f"threads: not all ACTIVE: {st_t}")
    if not ok_p:
        notes.append(f"processes: not all ACTIVE: {st_p}")
    notes.append(f"threads mode: {thr:.2f} % of one core ({N} components + Monitor, "
                 f"{window:.0f} s)")
    notes.append(f"processes mode: {proc:.2f} % of one core in total "
                 f"(launcher process {own:.2f} %, {N} component processes {proc - own:.2f} %)")
    one = {"n": 1, "min": thr, "median": thr, "p99": thr, "mean": thr}
    res = BenchResult(
        id="P6", what=f"idle CPU, {N} components at rest, threads mode",
        command="python -m bench.p6_idle_cpu" + (" --quick" if args.quick else ""),
        unit="% core", ours=one, baseline=None, ratio=thr / LIMIT,
        goal=f"≤ {LIMIT:g} % of one core (ratio = CPU / {LIMIT:g} %)", met=thr <= LIMIT,
        correct=ok_t and ok_p, notes=notes, quick=args.quick,
        extra={"processes_total": proc, "processes_launcher": own, "window_s": window},
    )
    return emit(res, save=not args.no_save)


if __name__ == "__main__":
    raise SystemExit(main())
