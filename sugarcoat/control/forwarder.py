"""In a component process: the control plane's end of the events the component hosts.

The events a component hosts run inside its process (processes mode); their trace records
reach the launcher's control plane over ``<component>/_sugar_firings`` (``EventFiring``,
reliable, transient-local depth 50). The trace listener only queues the record (a
:class:`~sugarcoat.control.firing_queue.FiringQueue`: one wake-up per batch); a daemon
thread converts and publishes it, off the event's worker. ``<component>/_sugar_trigger``
(``ControlCommand``, target: the event) fires one of them by hand for ``sugar trigger``.
"""

from __future__ import annotations

import threading
from typing import Any

from sugarcoat.control.firing_queue import FiringQueue
from sugarcoat.control.names import HOSTED_TRIGGER, MAX_TARGET, hosted_firings_topic
from sugarcoat.control.records import fill_firing

__all__ = ["HostedFirings"]

_QUEUE_MAX = 1000


class HostedFirings:
    """Forwards the process's firings (``TraceRecorder.shared()``) from ``node``.

    Args:
        node: the component's node (owns the publisher).
        recorder: the recorder to follow (default: the process-wide one).
    """

    def __init__(self, node: Any, recorder: Any = None) -> None:
        from sugarcoat_interfaces.msg import EventFiring
        from sugarcoat_interfaces.srv import ControlCommand

        from sugarcoat.control.server import firings_qos
        from sugarcoat.core.trace import TraceRecorder

        self._cls = EventFiring
        self._pub = node.create_publisher(EventFiring, hosted_firings_topic(node.get_name()),
                                          firings_qos())
        self._queue = FiringQueue(_QUEUE_MAX)
        self._stop = threading.Event()
        self._node = node
        self._trigger = node.create_service(
            ControlCommand, f"{node.get_name()}/{HOSTED_TRIGGER}", self._on_trigger)
        self._recorder = recorder or TraceRecorder.shared()
        self._recorder.add_listener(self._on_record)
        self._thread = threading.Thread(target=self._run, name="sugar-firings", daemon=True)
        self._thread.start()

    def _on_trigger(self, req: Any, resp: Any) -> Any:
        """Fire the hosted event ``req.target`` (queued: never blocks the executor)."""
        name = req.target[:MAX_TARGET]
        resp.success = self._node.fire_hosted_event(name)
        if resp.success:
            resp.result_json = '{"event": %s, "run_by": %s}' % (  # noqa: UP031 - JSON
                _quote(name), _quote(self._node.get_name()))
        else:
            resp.error_msg = (f"event {name!r} is not running in {self._node.get_name()!r}"
                              " (is the component active?)")
        return resp

    def _on_record(self, record: Any) -> None:
        self._queue.put(record)

    def _run(self) -> None:
        while not self._stop.is_set():
            self._queue.wait(1.0, self._stop)
            for record in self._queue.take():
                try:
                    self._pub.publish(fill_firing(self._cls(), record, "", ""))
                except Exception:  # noqa: BLE001 - the node is going away
                    return

    def close(self) -> None:
        """Stop forwarding (what is queued is published first) and serving triggers."""
        try:
            self._node.destroy_service(self._trigger)
        except Exception:  # noqa: BLE001,S110 - the node is going away
            pass
        try:
            self._recorder._listeners.remove(self._on_record)
        except ValueError:
            pass
        self._stop.set()
        self._queue.wake()
        self._thread.join(timeout=1.0)


def _quote(text: str) -> str:
    import json

    return json.dumps(text)

