"""Helpers for the io tests: waiting on conditions and comparing decoded data."""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

__all__ = ["Spinner", "assert_same", "wait_for"]


def wait_for(
    predicate: Callable[[], bool],
    timeout: float = 5.0,
    interval: float = 0.01,
    on_retry: Callable[[], Any] | None = None,
    retry_every: float = 0.2,
) -> bool:
    """Poll ``predicate`` until it is true or ``timeout`` passes; optionally call
    ``on_retry`` every ``retry_every`` seconds (e.g. re-publish). Returns the last value."""
    deadline = time.monotonic() + timeout
    next_retry = time.monotonic() + retry_every
    while True:
        if predicate():
            return True
        now = time.monotonic()
        if now >= deadline:
            return bool(predicate())
        if on_retry is not None and now >= next_retry:
            on_retry()
            next_retry = now + retry_every
        time.sleep(interval)


def assert_same(got: Any, expected: Any, path: str = "value") -> None:
    """Deep comparison: numpy arrays (exact for ints, close for floats), dicts (the keys of
    ``expected``), sequences, floats (close) and everything else by ``==``."""
    if isinstance(expected, np.ndarray) or isinstance(got, np.ndarray):
        got_arr, exp_arr = np.asarray(got), np.asarray(expected)
        assert got_arr.shape == exp_arr.shape, f"{path}: shape {got_arr.shape} != {exp_arr.shape}"
        if exp_arr.dtype.names:
            assert got_arr.dtype.names == exp_arr.dtype.names, f"{path}: fields differ"
            for name in exp_arr.dtype.names:
                assert_same(got_arr[name], exp_arr[name], f"{path}.{name}")
        elif exp_arr.dtype.kind in "fc":
            np.testing.assert_allclose(got_arr, exp_arr, rtol=1e-6, atol=1e-6, err_msg=path)
        else:
            np.testing.assert_array_equal(got_arr, exp_arr, err_msg=path)
    elif isinstance(expected, Mapping):
        assert isinstance(got, Mapping), f"{path}: {type(got).__name__} is not a mapping"
        for key, value in expected.items():
            assert key in got, f"{path}: missing key {key!r}"
            assert_same(got[key], value, f"{path}.{key}")
    elif isinstance(expected, (list, tuple)) and not isinstance(expected, str):
        assert len(got) == len(expected), f"{path}: length {len(got)} != {len(expected)}"
        for i, (g, e) in enumerate(zip(got, expected, strict=True)):
            assert_same(g, e, f"{path}[{i}]")
    elif isinstance(expected, float):
        assert isinstance(got, (int, float)), f"{path}: {got!r} is not a number"
        close = math.isclose(got, expected, rel_tol=1e-6, abs_tol=1e-9)
        assert close, f"{path}: {got} != {expected}"
    else:
        assert got == expected, f"{path}: {got!r} != {expected!r}"
        assert type(got) is type(expected), f"{path}: type {type(got)} != {type(expected)}"


class Spinner:
    """One EventsExecutor per node, each in its own thread (as threads mode spins them)."""

    def __init__(self, context: Any) -> None:
        self.context = context
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self.executors: list[Any] = []

    def add(self, node: Any, spin: bool = True) -> Any:
        from rclpy.experimental import EventsExecutor

        ex = EventsExecutor(context=self.context)
        ex.add_node(node)
        self.executors.append(ex)
        if spin:
            self.spin(ex)
        return ex

    def spin(self, ex: Any) -> threading.Thread:
        def run() -> None:
            while not self._stop.is_set() and self.context.ok():
                ex.spin_once(timeout_sec=0.05)

        t = threading.Thread(target=run, daemon=True, name=f"spin-{len(self._threads)}")
        self._threads.append(t)
        t.start()
        return t

    def close(self) -> None:
        self._stop.set()
        for t in self._threads:
            t.join(timeout=2.0)
        for ex in self.executors:
            ex.shutdown(timeout_sec=0.5)
