"""P3a: bring-up to all ACTIVE in threads mode, 50 components.

Ours: ``Launcher`` (threads) with 50 ``ComponentSpec`` of ``demo.battery`` (one Float32
output, 1 Hz loop): from before the Launcher is made (its own context, the components
built, the Monitor, one executor per node, configure + activate in dependency order) until
``start()`` returns with every component ACTIVE.

Baseline in the same run (alternating with ours): raw rclpy, a fresh context, 50
``LifecycleNode`` each creating a Float32 publisher on configure and a 1 Hz timer on
activate, configured and activated by hand (``trigger_configure()`` /
``trigger_activate()``), no executor — the strict lower bound.

Goal: ≤ 1.5× (median of ours / median of the baseline).

    python -m bench.p3a_bringup_threads [--quick]
"""

from __future__ import annotations

import time
from typing import Any

from bench.common import BenchResult, as_dict, emit, isolate_ros, parse_args, stats

__all__ = ["main", "raw_bringup", "ours_bringup"]

N = 50


def raw_bringup(n: int) -> tuple[float, bool]:
    """Seconds to bring ``n`` raw lifecycle nodes to ACTIVE (then torn down)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
    from rclpy.signals import SignalHandlerOptions
    from std_msgs.msg import Float32

    class RawNode(LifecycleNode):
        def on_configure(self, state: Any) -> TransitionCallbackReturn:
            self.pub = self.create_lifecycle_publisher(Float32, f"{self.get_name()}/level", 10)
            return TransitionCallbackReturn.SUCCESS

        def on_activate(self, state: Any) -> TransitionCallbackReturn:
            self.timer = self.create_timer(1.0, lambda: self.pub.publish(Float32(data=1.0)))
            return super().on_activate(state)

    t0 = time.perf_counter()
    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    nodes = [RawNode(f"raw_{i}", context=ctx) for i in range(n)]
    for node in nodes:
        node.trigger_configure()
    for node in nodes:
        node.trigger_activate()
    dt = time.perf_counter() - t0
    ok = all(node._state_machine.current_state[1] == "active" for node in nodes)
    for node in nodes:
        node.destroy_node()
    ctx.try_shutdown()
    return dt, ok


def ours_bringup(n: int) -> tuple[float, bool, dict[str, str]]:
    """Seconds for ``Launcher.start()`` of ``n`` components (threads); then stopped."""
    from sugarcoat.launch import Launcher
    from sugarcoat.launch.description import ComponentSpec

    specs = [ComponentSpec(name=f"bat_{i}",
                           component_type="sugarcoat.demo.battery:BatterySimulator",
                           outputs=[{"name": f"bat_{i}/level", "msg_type": "Float32"}],
                           config={"loop_rate": 1.0})
             for i in range(n)]
    t0 = time.perf_counter()
    launcher = Launcher(activation_timeout=60.0, name="p3a")
    try:
        launcher.add_pkg(specs)
        launcher.start()
        dt = time.perf_counter() - t0
        states = {k: v.lifecycle_state for k, v in launcher.status().items()}
    finally:
        launcher.stop()
    return dt, set(states.values()) == {"active"} and len(states) == n, states


def main(argv: list[str] | None = None) -> int:
    args = parse_args(__doc__ or "", argv)
    isolate_ros()
    repeats = 2 if args.quick else 5
    raw_bringup(5)  # warm-up: imports, the first participant
    ours_bringup(2)
    base, ours, notes, ok = [], [], [], True
    for r in range(repeats):
        for which in (("raw", "ours") if r % 2 == 0 else ("ours", "raw")):
            if which == "raw":
                dt, good = raw_bringup(N)
                base.append(dt)
            else:
                dt, good, states = ours_bringup(N)
                ours.append(dt)
                if not good:
                    notes.append(f"round {r}: not all ACTIVE: "
                                 f"{sorted(set(states.values()))}")
            ok = ok and good
    s_o, s_b = stats(ours), stats(base)
    ratio = s_o.median / s_b.median
    notes.append(f"{N} components; ours {', '.join(f'{x:.2f}' for x in ours)} s; "
                 f"raw {', '.join(f'{x:.2f}' for x in base)} s")
    res = BenchResult(
        id="P3a", what=f"bring-up to all ACTIVE, threads, {N} components",
        command="python -m bench.p3a_bringup_threads" + (" --quick" if args.quick else ""),
        unit="s", ours=as_dict(s_o), baseline=as_dict(s_b), ratio=ratio,
        goal="≤ 1.5× raw rclpy (lifecycle nodes configured and activated by hand)",
        met=ratio <= 1.5, correct=ok, notes=notes, quick=args.quick,
    )
    return emit(res, save=not args.no_save)


if __name__ == "__main__":
    raise SystemExit(main())
