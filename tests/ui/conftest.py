"""Fixtures of the dashboard tests: one real ``sugar run tests/ui/systems/ui_demo.yaml --ui``
for the whole package (its own process and dashboard), a test peer node, and an in-process
Hub with the framework's test client over the same running system."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import httpx
import pytest

from sugarcoat.testing import wait_until
from tests.ui.harness import Peer, UiRun


def components_of(state: dict[str, Any], system: str = "ui_demo") -> dict[str, Any]:
    """``{component: row}`` of ``system`` in a ``/api/state`` answer."""
    return {c["name"]: c for h in state.get(system, {}).values() for c in h["components"]}


def all_active(get: Any) -> Any:
    """The state once both components are active (polls ``get('/api/state')``)."""
    def ready() -> Any:
        state = get("/api/state").json()
        comps = components_of(state)
        return state if set(comps) == {"battery", "driver"} and all(
            c["lifecycle_state"] == "active" for c in comps.values()) else None

    return wait_until(ready, 40.0, 0.1)


@pytest.fixture(scope="session")
def ui_run(tmp_path_factory: pytest.TempPathFactory) -> Iterator[UiRun]:
    run = UiRun(tmp_path_factory.mktemp("ui") / "sugar-run.log")
    try:
        with httpx.Client(base_url=run.url, timeout=10.0) as http:
            assert all_active(http.get), f"not active: {run.output()}"
        yield run
    finally:
        code = run.stop()
        assert code == 0, run.output()


@pytest.fixture(scope="session")
def peer() -> Iterator[Peer]:
    p = Peer()
    try:
        yield p
    finally:
        p.close()


@pytest.fixture(scope="session")
def hub(ui_run: UiRun) -> Iterator[Any]:
    from sugarcoat.ui.hub import Hub

    h = Hub(["ui_demo"])
    try:
        assert h.wait_system("ui_demo", 20.0), "the hub never saw ui_demo"
        yield h
    finally:
        h.close()


@pytest.fixture(scope="session")
def api(hub: Any) -> Iterator[Any]:
    from fastapi.testclient import TestClient

    from sugarcoat.ui.app import create_app

    with TestClient(create_app(hub)) as client:
        assert all_active(client.get)
        yield client
