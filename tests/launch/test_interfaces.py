"""The backends and lifecycle drivers implement the Protocols the Launcher and sequencing
type them with (every method, with compatible parameters)."""

from __future__ import annotations

import inspect

import pytest

from sugarcoat.launch.backend import LauncherBackend
from sugarcoat.launch.lifecycle_driver import LifecycleDriver, LocalDriver, RemoteDriver
from sugarcoat.launch.processes_backend import ProcessesBackend
from sugarcoat.launch.threads_backend import ThreadsBackend


def _methods(proto: type) -> list[str]:
    return [n for n, v in vars(proto).items() if callable(v) and not n.startswith("_")]


@pytest.mark.parametrize(("impl", "proto"), [
    (ThreadsBackend, LauncherBackend), (ProcessesBackend, LauncherBackend),
    (LocalDriver, LifecycleDriver), (RemoteDriver, LifecycleDriver),
])
def test_implementation_has_every_method_of_its_protocol(impl: type, proto: type) -> None:
    assert _methods(proto), proto
    for name in _methods(proto):
        assert callable(getattr(impl, name, None)), f"{impl.__name__}.{name} is missing"
        want = list(inspect.signature(getattr(proto, name)).parameters)
        have = list(inspect.signature(getattr(impl, name)).parameters)
        assert have[:len(want)] == want, f"{impl.__name__}.{name}{have} vs {want}"


def test_backends_declare_the_protocols_attributes() -> None:
    for impl in (ThreadsBackend, ProcessesBackend):
        src = inspect.getsource(impl)
        for attr in LauncherBackend.__annotations__:
            assert f"self.{attr}" in src or f"\n    {attr} = " in src, (impl.__name__, attr)
