"""P3b: bring-up to all ACTIVE in processes mode, 10 components.

Ours: ``Launcher(multiprocessing)`` with 10 ``ComponentSpec`` of ``demo.battery`` (one
process each, 1 Hz loop): from before the Launcher is made until ``start()`` returns with
every component ACTIVE (children spawned, discovered, configured and activated over their
lifecycle services).

Baseline in the same run (alternating with ours): 10 bare rclpy processes, each creating
one node, from before the observing context is initialised in this process until all 10
nodes appear in its ROS graph.

Goal: ≤ 1.3× (median of ours / median of the baseline).

    python -m bench.p3b_bringup_processes [--quick]
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time

from bench.common import BenchResult, as_dict, emit, isolate_ros, parse_args, stats

__all__ = ["main", "raw_bringup", "ours_bringup"]

N = 10

_CHILD = r"""
import ctypes, signal, sys
ctypes.CDLL("libc.so.6").prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG: die with the bench
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
rclpy.init()
node = Node(sys.argv[1])
ex = SingleThreadedExecutor()
ex.add_node(node)
try:
    while rclpy.ok():
        ex.spin_once(timeout_sec=0.2)
except BaseException:
    pass
"""


def _reap(procs: list[subprocess.Popen[bytes]]) -> None:
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    deadline = time.monotonic() + 2.0
    for p in procs:
        try:
            p.wait(timeout=max(0.05, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def raw_bringup(n: int, tag: str, timeout: float = 30.0) -> tuple[float, bool]:
    """Seconds until ``n`` fresh processes' nodes are all seen from this process."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions

    names = {f"p3b_raw_{tag}_{i}" for i in range(n)}
    procs: list[subprocess.Popen[bytes]] = []
    t0 = time.perf_counter()
    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    observer = Node(f"p3b_observer_{tag}", context=ctx)
    ok = False
    try:
        for name in sorted(names):
            procs.append(subprocess.Popen([sys.executable, "-c", _CHILD, name]))  # noqa: S603
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if names <= set(observer.get_node_names()):
                ok = True
                break
            time.sleep(0.005)
        dt = time.perf_counter() - t0
    finally:
        _reap(procs)
        observer.destroy_node()
        ctx.try_shutdown()
    return dt, ok


def ours_bringup(n: int, tag: str) -> tuple[float, bool, dict[str, str]]:
    """Seconds for ``Launcher.start()`` of ``n`` components in processes mode; then stopped."""
    from sugarcoat.launch import Launcher
    from sugarcoat.launch.description import ComponentSpec

    specs = [ComponentSpec(name=f"p3b_{tag}_{i}",
                           component_type="sugarcoat.demo.battery:BatterySimulator",
                           outputs=[{"name": f"p3b_{tag}_{i}/level", "msg_type": "Float32"}],
                           config={"loop_rate": 1.0})
             for i in range(n)]
    t0 = time.perf_counter()
    launcher = Launcher(activation_timeout=60.0, name=f"p3b_{tag}")
    states: dict[str, str] = {}
    try:
        launcher.add_pkg(specs, multiprocessing=True)
        launcher.start()
        dt = time.perf_counter() - t0
        states = {k: v.lifecycle_state for k, v in launcher.status().items()}
    finally:
        launcher.stop()
    return dt, set(states.values()) == {"active"} and len(states) == n, states


def main(argv: list[str] | None = None) -> int:
    args = parse_args(__doc__ or "", argv)
    isolate_ros()
    repeats = 2 if args.quick else 6
    base, ours, notes, ok = [], [], [], True
    for r in range(repeats):
        for which in (("raw", "ours") if r % 2 == 0 else ("ours", "raw")):
            if which == "raw":
                dt, good = raw_bringup(N, str(r))
                base.append(dt)
                if not good:
                    notes.append(f"round {r}: raw nodes not all discovered")
            else:
                dt, good, states = ours_bringup(N, str(r))
                ours.append(dt)
                if not good:
                    notes.append(f"round {r}: not all ACTIVE: {states}")
            ok = ok and good
    s_o, s_b = stats(ours), stats(base)
    ratio = s_o.median / s_b.median
    notes.append(f"{N} processes; ours {', '.join(f'{x:.2f}' for x in ours)} s; "
                 f"raw {', '.join(f'{x:.2f}' for x in base)} s")
    res = BenchResult(
        id="P3b", what=f"bring-up to all ACTIVE, processes, {N} components",
        command="python -m bench.p3b_bringup_processes" + (" --quick" if args.quick else ""),
        unit="s", ours=as_dict(s_o), baseline=as_dict(s_b), ratio=ratio,
        goal="≤ 1.3× raw rclpy (bare processes, each a node, until all discovered)",
        met=ratio <= 1.3, correct=ok, notes=notes, quick=args.quick,
    )
    return emit(res, save=not args.no_save)


if __name__ == "__main__":
    raise SystemExit(main())
