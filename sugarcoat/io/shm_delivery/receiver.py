"""The receiver thread of shared-memory delivery (one per process)."""

from __future__ import annotations

import contextlib
import os
import selectors
import threading

from sugarcoat.io.shm_delivery.layout import PREPARE_AFTER_S
from sugarcoat.io.shm_delivery.subscription import ShmSubscription

__all__ = ["Receiver"]


class Receiver:
    """The process's receiver thread: waits on every registered socket."""

    def __init__(self) -> None:
        self._sel = selectors.DefaultSelector()
        self._wake_r, self._wake_w = os.pipe()
        os.set_blocking(self._wake_r, False)
        self._sel.register(self._wake_r, selectors.EVENT_READ, None)
        self._changes: list[tuple[bool, ShmSubscription]] = []
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._run, name="sugar-shm-rx", daemon=True)
        self._thread.start()

    def _change(self, add: bool, sub: ShmSubscription) -> None:
        with self._lock:
            self._changes.append((add, sub))
        with contextlib.suppress(OSError):
            os.write(self._wake_w, b"x")

    def add(self, sub: ShmSubscription) -> None:
        self._change(True, sub)

    def remove(self, sub: ShmSubscription) -> None:
        self._change(False, sub)

    def _apply(self) -> None:
        with contextlib.suppress(OSError):
            os.read(self._wake_r, 4096)
        with self._lock:
            changes, self._changes = self._changes, []
        for add, sub in changes:
            if sub.sock is None:
                continue
            if add:
                with contextlib.suppress(ValueError, KeyError, OSError):
                    self._sel.register(sub.sock, selectors.EVENT_READ, sub)
            else:
                with contextlib.suppress(ValueError, KeyError, OSError):
                    self._sel.unregister(sub.sock)
                sub.close()

    def _run(self) -> None:
        idle: set[ShmSubscription] = set()  # took a message since it last made one ahead
        while True:
            events = self._sel.select(timeout=PREPARE_AFTER_S if idle else 5.0)
            if not events:  # quiet for a moment: make the next messages ahead
                for sub in idle:
                    with contextlib.suppress(Exception):
                        sub.prepare()
                idle.clear()
            for key, _ in events:
                if key.data is None:
                    self._apply()
                    idle = {s for s in idle if s.sock is not None}
                else:
                    try:
                        key.data.readable()
                    except Exception:  # noqa: BLE001 - one bad subscription, not the thread
                        key.data.refused += 1
                    idle.add(key.data)
