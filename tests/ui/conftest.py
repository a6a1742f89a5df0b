"""Fixtures of the dashboard tests: one real ``sugar run tests/ui/systems/ui_demo.yaml --ui``
for the whole package (its own process and dashboard), a test peer node, and an in-process
Hub with the framework's test client over the same running system.

The fixtures live as long as the package's tests (scope ``package``), which run together
in one xdist worker (their modules' group ``ui``): the running ``ui_demo`` system has nodes
named ``battery`` and ``driver`` and must not outlive the package into other tests of the
same worker's ROS domain, where other systems bring up nodes of the same names."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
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


@pytest.fixture(scope="package")
def ui_run(tmp_path_factory: pytest.TempPathFactory) -> Iterator[UiRun]:
    run = UiRun(tmp_path_factory.mktemp("ui") / "sugar-run.log")
    try:
        with httpx.Client(base_url=run.url, timeout=10.0) as http:
            assert all_active(http.get), f"not active: {run.output()}"
        yield run
    finally:
        code = run.stop()
        assert code == 0, run.output()
        from sugarcoat.testing import pid_alive

        assert not [p for p in run.children if pid_alive(p)], "the dashboard outlived sugar run"


@pytest.fixture(scope="package")
def peer() -> Iterator[Peer]:
    p = Peer()
    try:
        yield p
    finally:
        p.close()


@pytest.fixture(scope="package")
def hub(ui_run: UiRun) -> Iterator[Any]:
    from sugarcoat.ui.hub import Hub

    h = Hub(["ui_demo"])
    try:
        assert h.wait_system("ui_demo", 20.0), "the hub never saw ui_demo"
        yield h
    finally:
        h.close()


@pytest.fixture(scope="package")
def api(hub: Any) -> Iterator[Any]:
    from fastapi.testclient import TestClient

    from sugarcoat.ui.app import create_app

    with TestClient(create_app(hub)) as client:
        assert all_active(client.get)
        yield client


# --- the browser (real headless Chromium through Playwright) -----------------------------
CHROMIUM = os.environ.get("SUGAR_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: Any) -> Iterator[None]:
    """Keep each phase's report on the item (``rep_call``), for screenshots on failure."""
    outcome = yield
    rep = outcome.get_result()
    setattr(item, f"rep_{rep.when}", rep)


@pytest.fixture(scope="package")
def browser() -> Iterator[Any]:
    """Chromium, headless. Missing: a skip on a developer's machine, a failure in CI."""
    reason = None
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        reason = "playwright is not installed (make setup installs it)"
    if reason is None and not Path(CHROMIUM).exists():
        reason = f"no Chromium at {CHROMIUM} (apt install chromium; .ci/run does)"
    if reason is not None:
        if os.environ.get("CI"):
            pytest.fail(f"browser tests cannot run in CI: {reason}")
        pytest.skip(reason)
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        try:
            yield b
        finally:
            b.close()


@pytest.fixture
def page(browser: Any, ui_run: UiRun, request: pytest.FixtureRequest,
         tmp_path: Path) -> Iterator[Any]:
    """A fresh page on the dashboard of ``sugar run --ui``; a screenshot on failure."""
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    pg = context.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda exc: errors.append(str(exc)))
    pg.goto(ui_run.url)
    pg.locator("#conn.on").wait_for(timeout=15000)
    try:
        yield pg
        assert errors == [], f"JavaScript errors on the page: {errors}"
    finally:
        rep = getattr(request.node, "rep_call", None)
        if rep is not None and rep.failed:
            shot = tmp_path / "failure.png"
            pg.screenshot(path=str(shot), full_page=True)
            print(f"screenshot: {shot}")
        context.close()
