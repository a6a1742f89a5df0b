"""Run ``sugar run`` as a subprocess and watch its effects from an outside ROS node.

:class:`Observer` is an ordinary rclpy node in the test's (private) domain that records
which predicates on which topics have held (/rosout with transient-local history, so late
joiners see earlier lines). :func:`run_and_observe` starts ``sugar run``, waits with a
deadline until every check held (or the run ended), stops it with SIGINT and returns what
happened, including every child process it saw.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sugarcoat.testing import children_of

__all__ = ["SUGAR", "Check", "Observer", "RunOutcome", "run_and_observe"]

SUGAR = str(Path(sys.executable).with_name("sugar"))

#: (topic, ROS type name, predicate on a message, what it proves)
Check = tuple[str, str, Callable[[Any], bool], str]


class Observer:
    """A plain rclpy node recording which predicates have held."""

    def __init__(self, checks: list[tuple[str, str, Callable[[Any], bool], str]]) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy

        from sugarcoat.io.introspection import msg_class_from_name

        self.ctx = Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node("example_observer", context=self.ctx)
        self.seen: dict[str, bool] = {what: False for *_, what in checks}
        self.first_seen: dict[str, float] = {}  # what -> time.monotonic() it first held
        self.counts: dict[str, int] = {}  # what -> how many messages matched
        self.lock = threading.Lock()
        for topic, type_name, pred, what in checks:
            cls = msg_class_from_name(type_name)
            # /rosout keeps its history for late joiners (transient local, like rqt_console)
            durability = (QoSDurabilityPolicy.TRANSIENT_LOCAL if topic == "/rosout"
                          else QoSDurabilityPolicy.VOLATILE)
            qos = QoSProfile(depth=1000 if topic == "/rosout" else 100,
                             reliability=QoSReliabilityPolicy.RELIABLE, durability=durability)

            def cb(msg: Any, pred: Callable[[Any], bool] = pred, what: str = what) -> None:
                try:
                    ok = bool(pred(msg))
                except Exception:
                    ok = False
                if ok:
                    with self.lock:
                        self.seen[what] = True
                        self.first_seen.setdefault(what, time.monotonic())
                        self.counts[what] = self.counts.get(what, 0) + 1

            self.node.create_subscription(cls, topic, cb, qos)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.1)

    def wait_all(self, timeout: float, proc: subprocess.Popen[str]) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if all(self.seen.values()):
                    return True
            if proc.poll() is not None:
                return False
            time.sleep(0.05)
        return False

    def close(self) -> None:
        self._stop.set()
        self.thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        self.ctx.try_shutdown()



@dataclass
class RunOutcome:
    """What one observed ``sugar run`` did."""

    observed: bool
    missing: list[str]
    returncode: int | None
    output: str
    children: set[int] = field(default_factory=set)
    started: float = 0.0  # time.monotonic() when ``sugar run`` was started
    first_seen: dict[str, float] = field(default_factory=dict)  # check -> first held
    counts: dict[str, int] = field(default_factory=dict)  # check -> matching messages

    def why(self) -> str:
        """A failure message: what was not observed and the end of the output."""
        return f"not observed: {self.missing}\n{self.output[-6000:]}"


def run_and_observe(args: Sequence[str], checks: list[Check], timeout: float = 30.0,
                    linger: float = 0.0, command: Sequence[str] | None = None) -> RunOutcome:
    """``sugar run ARGS`` (or ``command``: any argv) until every check held (or ``timeout``
    s), then ``linger`` s more (to see what must not happen again), then SIGINT it."""
    observer = Observer(checks)
    started = time.monotonic()
    argv = list(command) if command is not None else [SUGAR, "run", *args]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    children: set[int] = set()
    ok = False
    out = ""
    try:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and proc.poll() is None and not ok:
            children.update(children_of(proc.pid))
            ok = observer.wait_all(0.5, proc)
        if ok and linger > 0:
            time.sleep(linger)  # a bounded observation window: nothing to wait for
        children.update(children_of(proc.pid))
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            out += proc.communicate()[0] or ""
        observer.close()
    missing = [w for w, seen in observer.seen.items() if not seen]
    return RunOutcome(ok, missing, proc.returncode, out, children, started,
                      dict(observer.first_seen), dict(observer.counts))
