"""The page in a real headless Chromium (Playwright), on ``sugar run ... --ui``.

Marked ``browser``: without Chromium they skip on a developer's machine and fail in CI.
"""

from __future__ import annotations

import time
from typing import Any

import pytest

from sugarcoat.testing import wait_until

pytestmark = [pytest.mark.ros, pytest.mark.browser, pytest.mark.timeout(240),
              pytest.mark.xdist_group("ui")]


def _row(page: Any, name: str, state: str | None = None) -> Any:
    """The component's table row (in lifecycle ``state``, when given)."""
    sel = f'#components tr[data-component="{name}"]'
    return page.locator(sel + (f'[data-state="{state}"]' if state else ""))


def test_page_shows_every_component_with_its_live_state(page: Any) -> None:
    for name in ("battery", "driver"):
        row = _row(page, name, "active")
        row.wait_for(timeout=10000)
        assert row.locator(".state").inner_text() == "active"
        assert row.locator(".health").inner_text() == "healthy"
        assert row.locator(".phase").inner_text() == "running"
    import shutil

    if shutil.which("dot"):  # the graph, coloured by state
        node = page.locator('#graph g.node[data-state="active"]')
        node.first.wait_for(timeout=10000)
        assert node.count() == 2
    page.locator('#topics .topic[data-topic="/ui_demo/battery"] canvas').wait_for()


def test_a_firing_appears_within_2_s_of_its_message(page: Any, peer: Any) -> None:
    peer.wait_monitor_matched()
    peer.send_alarm(0.0)  # the condition sees a low value first (on_change)
    sent = peer.send_alarm(7.25)
    item = page.locator('#events li.firing[data-event="alarm_high"]', has_text="7.25")
    item.first.wait_for(timeout=10000)
    latency = time.monotonic() - sent
    assert latency < 2.0, f"the firing showed after {latency:.2f} s"
    assert "log ✓" in item.first.inner_text()
    peer.send_alarm(0.0)
    page.reload()  # a page opened later shows the recent firings at once (history)
    page.locator('#events li.firing[data-event="alarm_high"]', has_text="7.25").first \
        .wait_for(timeout=5000)


def test_stop_start_and_restart_buttons(page: Any) -> None:
    _row(page, "driver", "active").wait_for(timeout=10000)
    _row(page, "driver").locator('button[data-cmd="stop"]').click()
    _row(page, "driver", "inactive").wait_for(timeout=15000)
    _row(page, "driver").locator(".cmd-result", has_text="stop → inactive").wait_for()
    _row(page, "driver").locator('button[data-cmd="start"]').click()
    _row(page, "driver", "active").wait_for(timeout=15000)
    _row(page, "driver").locator(".cmd-result", has_text="start → active").wait_for()
    _row(page, "driver").locator('button[data-cmd="restart"]').click()
    _row(page, "driver").locator(".cmd-result", has_text="restart → active") \
        .wait_for(timeout=40000)
    _row(page, "driver", "active").wait_for(timeout=10000)


def test_editing_a_config_field_sets_the_parameter_and_shows_refusals(
        page: Any, peer: Any) -> None:
    field = page.locator('input[data-field="driver.speed"]')
    note = page.locator('[data-refusal="driver.speed"]')
    field.fill("0.9")
    page.locator('button[data-set="driver.speed"]').click()
    note.filter(has_text="set").wait_for(timeout=15000)
    assert wait_until(lambda: peer.parameter("driver", "speed") == pytest.approx(0.9), 10.0)
    field.fill("-1")
    field.press("Enter")
    note.filter(has_text="in_range").wait_for(timeout=15000)
    assert "refused" in note.inner_text()
    assert peer.parameter("driver", "speed") == pytest.approx(0.9)
    field.fill("0.3")
    page.locator('button[data-set="driver.speed"]').click()
    note.filter(has_text="set").wait_for(timeout=15000)


def test_an_action_button_shows_its_result(page: Any) -> None:
    action = page.locator('.action:has(button[data-action="battery.recharge"])')
    action.locator('input[data-param="level"]').fill("46")
    action.locator("button").click()
    page.locator('[data-result="battery.recharge"]', has_text="→ true").wait_for(timeout=15000)


def test_a_topic_carrying_an_image_shows_a_picture(page: Any, peer: Any) -> None:
    img = page.locator('#topics img[data-topic="/ui_demo/camera"]')

    def shown() -> bool:
        peer.send_image(8, 6)
        # Both sizes in one evaluation: the page swaps in the next picture as new
        # messages arrive, and a picture still loading has no natural size yet.
        return img.count() > 0 and img.evaluate(
            "i => i.complete ? [i.naturalWidth, i.naturalHeight] : null") == [8, 6]

    assert wait_until(shown, 20.0, 0.3), "no 8x6 picture of the camera topic"


def test_a_config_field_shows_the_live_parameter_set_elsewhere(page: Any, peer: Any) -> None:
    field = page.locator('input[data-field="driver.speed"][data-source="live"]')
    field.wait_for(timeout=15000)
    assert float(field.input_value()) == pytest.approx(0.3)
    peer.set_parameter("driver", "speed", 0.45)  # as ros2 param set would: not the page
    try:
        page.wait_for_function(
            "() => document.querySelector('input[data-field=\"driver.speed\"]').value"
            " === '0.45'", timeout=10000)
        page.reload()  # a page opened later shows the live value too, not the file's 0.3
        page.locator('input[data-field="driver.speed"][data-source="live"]') \
            .wait_for(timeout=15000)
        assert float(page.locator('input[data-field="driver.speed"]').input_value()) \
            == pytest.approx(0.45)
    finally:
        peer.set_parameter("driver", "speed", 0.3)


def test_log_lines_show_with_their_level_and_as_text(page: Any) -> None:
    markup = '<img src=x onerror="window.__pwned=1"><b id="injected">bold</b>'
    action = page.locator('.action:has(button[data-action="battery.recharge"])')
    action.locator('input[data-param="level"]').fill(markup)  # not JSON: sent as a string
    action.locator("button").click()
    line = page.locator('ol.logs[data-logs="battery"] li.log[data-level="warn"]',
                        has_text='id="injected"')  # not an earlier test's line
    line.first.wait_for(timeout=15000)
    assert markup in line.first.inner_text()  # the component logged it; shown as text
    assert "not in 0..100" in line.first.inner_text()
    assert "WARN" in line.first.locator(".level").inner_text()
    assert page.locator("#injected").count() == 0
    assert page.evaluate("() => window.__pwned") is None
    driver = page.locator('ol.logs[data-logs="driver"] li', has_text='id="injected"')
    assert driver.count() == 0
