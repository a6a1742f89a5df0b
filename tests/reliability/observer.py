"""An outside ROS node for the fault tests: it watches what a running system does
(``<node>/status``, /rosout, chosen topics), publishes into it, serves a service that
accepts calls and never answers, and calls ``<node>/execute_method`` with a timeout.

Everything it learns is read with deadlines (``wait_for``), never after a fixed sleep.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable
from typing import Any

__all__ = ["Observer", "StatusSample"]


class StatusSample:
    """One ComponentStatus as received: ``t`` = monotonic arrival here; ``stamp`` = when
    the component's writer sent it (DDS source timestamp, wall clock s; None if unknown).

    Durations of what a component did are measured on ``stamp``: an arrival can be late
    (this process busy) where the sending was not."""

    __slots__ = ("status", "msg", "lifecycle_state", "t", "stamp")

    def __init__(self, msg: Any, info: Any = None) -> None:
        self.status = int(msg.status)
        self.msg = str(msg.msg)
        self.lifecycle_state = int(msg.lifecycle_state)
        self.t = time.monotonic()
        ns = info.get("source_timestamp") if isinstance(info, dict) else None
        self.stamp = ns / 1e9 if ns else None

    def __repr__(self) -> str:
        return f"<status {self.status} lc {self.lifecycle_state} {self.msg!r}>"


class Observer:
    """See the module doc. ``components``: the node names whose status is watched."""

    def __init__(self, components: list[str], topics: dict[str, str] | None = None,
                 name: str = "reliability_observer") -> None:
        import rclpy
        from rcl_interfaces.msg import Log
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
        from sugarcoat_interfaces.msg import ComponentStatus

        from sugarcoat.io.introspection import msg_class_from_name

        self.ctx = Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node(name, context=self.ctx)
        self._lock = threading.Lock()
        self.status: dict[str, list[StatusSample]] = {c: [] for c in components}
        self.rosout: list[str] = []
        self.topic_msgs: dict[str, list[Any]] = {}
        qos = QoSProfile(depth=200, reliability=QoSReliabilityPolicy.RELIABLE,
                         durability=QoSDurabilityPolicy.VOLATILE)
        for comp in components:
            self.node.create_subscription(
                ComponentStatus, f"/{comp}/status",
                lambda m, info, c=comp: self._append(self.status[c], StatusSample(m, info)),
                qos)
        self.node.create_subscription(Log, "/rosout",
                                      lambda m: self._append(self.rosout, m.msg), qos)
        for topic, type_name in (topics or {}).items():
            store = self.topic_msgs.setdefault(topic, [])
            self.node.create_subscription(msg_class_from_name(type_name), topic,
                                          lambda m, s=store: self._append(s, m), qos)
        self._pubs: dict[str, Any] = {}
        self._release = threading.Event()
        self.black_hole_calls = 0
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        # a second node/executor for the service that never answers (it blocks its thread)
        self._hole_node: Any = None
        self._hole_exec: Any = None
        self._stop = threading.Event()
        self._threads = [threading.Thread(target=self._spin, args=(self.executor,),
                                          daemon=True)]
        self._threads[0].start()

    # ---------------------------------------------------------------- plumbing
    def _append(self, store: list[Any], item: Any) -> None:
        with self._lock:
            store.append(item)

    def _spin(self, executor: Any) -> None:
        while not self._stop.is_set():
            try:
                executor.spin_once(timeout_sec=0.1)
            except Exception:  # context shut down under us
                if self._stop.is_set():
                    return

    def wait_for(self, pred: Callable[[], Any], timeout: float, what: str = "") -> Any:
        """Poll ``pred`` (under the lock) until truthy; AssertionError after ``timeout``."""
        deadline = time.monotonic() + timeout
        while True:
            with self._lock:
                value = pred()
            if value:
                return value
            if time.monotonic() >= deadline:
                raise AssertionError(f"timed out after {timeout:g}s waiting for {what}")
            time.sleep(0.02)

    # ---------------------------------------------------------------- queries
    def statuses(self, comp: str, since: float = 0.0) -> list[StatusSample]:
        with self._lock:
            return [s for s in self.status[comp] if s.t >= since]

    def beating(self, comp: str, since: float, count: int = 2) -> bool:
        """At least ``count`` statuses of ``comp`` since ``since`` (no lock: for wait_for)."""
        return sum(1 for s in self.status[comp] if s.t >= since) >= count

    def logged(self, text: str, since_index: int = 0) -> bool:
        return any(text in line for line in self.rosout[since_index:])

    def rosout_mark(self) -> int:
        with self._lock:
            return len(self.rosout)

    # ---------------------------------------------------------------- actions
    def publisher(self, topic: str, type_name: str, depth: int = 50) -> Any:
        from rclpy.qos import QoSProfile, QoSReliabilityPolicy

        from sugarcoat.io.introspection import msg_class_from_name

        if topic not in self._pubs:
            self._pubs[topic] = self.node.create_publisher(
                msg_class_from_name(type_name), topic,
                QoSProfile(depth=depth, reliability=QoSReliabilityPolicy.RELIABLE))
        return self._pubs[topic]

    def publish(self, topic: str, type_name: str, msg: Any, subscribers: int = 1,
                timeout: float = 15.0) -> None:
        """Publish once ``subscribers`` readers are matched (deadline ``timeout``)."""
        pub = self.publisher(topic, type_name)
        self.wait_for(lambda: pub.get_subscription_count() >= subscribers, timeout,
                      f"{subscribers} subscriber(s) on {topic}")
        pub.publish(msg)

    def serve_black_hole(self, name: str = "/faults/black_hole") -> None:
        """A std_srvs/Trigger server that accepts every call and never answers."""
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from std_srvs.srv import Trigger

        self._hole_node = rclpy.create_node("black_hole", context=self.ctx)

        def never(req: Any, resp: Any) -> Any:
            with self._lock:
                self.black_hole_calls += 1
            self._release.wait()  # until close()
            return resp

        self._hole_node.create_service(Trigger, name, never)
        self._hole_exec = SingleThreadedExecutor(context=self.ctx)
        self._hole_exec.add_node(self._hole_node)
        t = threading.Thread(target=self._spin, args=(self._hole_exec,), daemon=True)
        t.start()
        self._threads.append(t)

    def execute_method(self, comp: str, method: str, kwargs: dict[str, Any] | None = None,
                       timeout: float = 5.0, discovery_timeout: float | None = None) -> Any:
        """Call ``/<comp>/execute_method``; the response, or None on timeout (the service is
        waited for ``discovery_timeout`` s, default ``timeout``)."""
        from sugarcoat_interfaces.srv import ExecuteMethod

        client = self.node.create_client(ExecuteMethod, f"/{comp}/execute_method")
        try:
            wait = timeout if discovery_timeout is None else discovery_timeout
            if not client.wait_for_service(timeout_sec=wait):
                raise AssertionError(f"/{comp}/execute_method not available")
            req = ExecuteMethod.Request(name=method, kwargs_json=json.dumps(kwargs or {}))
            future = client.call_async(req)
            done = threading.Event()
            future.add_done_callback(lambda _f: done.set())
            if not done.wait(timeout):
                future.cancel()
                return None
            return future.result()
        finally:
            self.node.destroy_client(client)

    def call(self, srv_type: Any, name: str, request: Any, timeout: float = 5.0) -> Any:
        """Call any service ``name``; the response, or None on timeout."""
        client = self.node.create_client(srv_type, name)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise AssertionError(f"{name} not available")
            future = client.call_async(request)
            done = threading.Event()
            future.add_done_callback(lambda _f: done.set())
            if not done.wait(timeout):
                future.cancel()
                return None
            return future.result()
        finally:
            self.node.destroy_client(client)

    def set_parameter(self, comp: str, name: str, value: Any, timeout: float = 5.0) -> Any:
        """``/<comp>/set_parameters`` with one parameter; its SetParametersResult."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
        resp = self.call(SetParameters, f"/{comp}/set_parameters", req, timeout)
        assert resp is not None, f"/{comp}/set_parameters did not answer"
        return resp.results[0]

    def close(self) -> None:
        self._release.set()
        self._stop.set()
        for t in self._threads:
            t.join(timeout=5)
        for ex in (self.executor, self._hole_exec):
            if ex is not None:
                ex.shutdown(timeout_sec=1)
        if self._hole_node is not None:
            self._hole_node.destroy_node()
        self.node.destroy_node()
        self.ctx.try_shutdown()
