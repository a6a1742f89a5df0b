"""P4: recovery — ``kill -9`` of a component process → ACTIVE again.

Processes mode, one ``demo.battery`` component, restart policy ``on-failure`` with no
backoff. Each round: a fresh Launcher is started (the **cold start**: from before the
Launcher is made until ``start()`` returns with the component ACTIVE — the baseline), then
the component's process is SIGKILLed a few times, each time measuring until
``status()`` reports it ACTIVE again in a new process (ours).

Goal: recovery ≤ 1.5× the cold start of the same component (medians).

Reference (not the goal): the same kill → respawn with raw rclpy only — a bare process
serving ``std_srvs/Trigger``, killed with SIGKILL and started again; the time until a client
in this process gets an answer, first start vs restarts. It shows what Fast DDS itself
costs to rediscover a replaced participant.

    python -m bench.p4_recovery [--quick]
"""

from __future__ import annotations

import os
import signal
import time

from bench.common import BenchResult, as_dict, emit, isolate_ros, parse_args, stats

__all__ = ["main"]

NAME = "p4_battery"


def _round(tag: str, kills: int, notes: list[str]) -> tuple[float, list[float], bool]:
    from sugarcoat.launch import Launcher, RestartPolicy
    from sugarcoat.launch.description import ComponentSpec

    spec = ComponentSpec(name=NAME, component_type="sugarcoat.demo.battery:BatterySimulator",
                         outputs=[{"name": f"{NAME}/level", "msg_type": "Float32"}],
                         config={"loop_rate": 1.0})
    t0 = time.perf_counter()
    la = Launcher(activation_timeout=60.0, name=f"p4_{tag}",
                  restart_policy=RestartPolicy("on-failure", max_restarts=100, backoff=0.0))
    recov: list[float] = []
    ok = True
    try:
        la.add_pkg([spec], multiprocessing=True)
        la.start()
        cold = time.perf_counter() - t0
        for k in range(kills):
            info = la.status()[NAME]
            old = info.pid
            if info.lifecycle_state != "active" or not old:
                ok = False
                notes.append(f"round {tag}: not ACTIVE before kill {k}: {info}")
                break
            t1 = time.perf_counter()
            os.kill(old, signal.SIGKILL)
            deadline = time.monotonic() + 30.0
            while time.monotonic() < deadline:
                info = la.status()[NAME]
                if info.lifecycle_state == "active" and info.pid not in (None, old) \
                        and info.phase == "running":
                    break
                time.sleep(0.002)
            else:
                ok = False
                notes.append(f"round {tag}: not ACTIVE again after kill {k}: {info}")
                break
            recov.append(time.perf_counter() - t1)
    finally:
        la.stop()
    return cold, recov, ok


_SERVER = r"""
import ctypes, signal
ctypes.CDLL("libc.so.6").prctl(1, signal.SIGKILL)
import rclpy
from rclpy.node import Node
from std_srvs.srv import Trigger
rclpy.init()
node = Node("p4_raw_server")
def cb(req, resp):
    resp.success = True
    return resp
node.create_service(Trigger, "p4_raw/trigger", cb)
rclpy.spin(node)
"""


def raw_respawn(times: int) -> list[float]:
    """Raw rclpy: [first start, restart after SIGKILL, ...] → first service answer (s)."""
    import subprocess
    import sys
    import threading

    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions
    from std_srvs.srv import Trigger

    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    node = Node("p4_raw_client", context=ctx)
    cli = node.create_client(Trigger, "p4_raw/trigger")
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set():
            ex.spin_once(timeout_sec=0.1)

    th = threading.Thread(target=spin, daemon=True)
    th.start()
    out: list[float] = []
    proc = None
    try:
        for _ in range(times):
            t0 = time.perf_counter()
            proc = subprocess.Popen([sys.executable, "-c", _SERVER])  # noqa: S603
            deadline = time.monotonic() + 20.0
            while time.monotonic() < deadline:
                if not cli.service_is_ready():
                    time.sleep(0.005)
                    continue
                done = threading.Event()
                fut = cli.call_async(Trigger.Request())
                fut.add_done_callback(lambda _f, d=done: d.set())
                if done.wait(0.1):
                    out.append(time.perf_counter() - t0)
                    break
                cli.remove_pending_request(fut)
            proc.kill()
            proc.wait()
    finally:
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait()
        stop.set()
        th.join(timeout=2.0)
        node.destroy_node()
        ctx.try_shutdown()
    return out


def main(argv: list[str] | None = None) -> int:
    args = parse_args(__doc__ or "", argv)
    isolate_ros()
    rounds, kills = (2, 2) if args.quick else (5, 3)
    colds, recovs, notes, ok = [], [], [], True
    for r in range(rounds):
        cold, rec, good = _round(str(r), kills, notes)
        colds.append(cold)
        recovs.extend(rec)
        ok = ok and good and len(rec) == kills
    raw = raw_respawn(3 if args.quick else 5)
    if len(raw) >= 2:
        notes.append(f"raw rclpy reference: first start → answer {raw[0]:.2f} s; after SIGKILL "
                     f"→ answer {', '.join(f'{x:.2f}' for x in raw[1:])} s")
    s_o, s_b = stats(recovs), stats(colds)
    ratio = s_o.median / s_b.median if recovs else float("nan")
    notes.append(f"cold starts {', '.join(f'{x:.2f}' for x in colds)} s; "
                 f"recoveries {', '.join(f'{x:.2f}' for x in recovs)} s")
    res = BenchResult(
        id="P4", what="recovery: kill -9 of a component process → ACTIVE again",
        command="python -m bench.p4_recovery" + (" --quick" if args.quick else ""),
        unit="s", ours=as_dict(s_o), baseline=as_dict(s_b), ratio=ratio,
        goal="≤ 1.5× the cold start of the same component", met=bool(ratio <= 1.5),
        correct=ok, notes=notes, quick=args.quick,
        extra={"raw_first_start": raw[0] if raw else None,
               "raw_restarts": raw[1:],
               "raw_restart_ratio": (stats(raw[1:]).median / raw[0]) if len(raw) >= 2 else None},
    )
    return emit(res, save=not args.no_save)


if __name__ == "__main__":
    raise SystemExit(main())
