"""The control plane of a Python-API Launcher: served in-process, one per system part."""

from __future__ import annotations

import time

import pytest

from sugarcoat.errors import ControlError
from sugarcoat.launch import Launcher
from tests.launch.helpers import spec, wait_until

pytestmark = pytest.mark.timeout(120)


def test_exclusive_second_launcher_is_refused_before_it_creates_anything() -> None:
    first = Launcher(name="lock_case", activation_timeout=20.0)
    first.add_pkg([spec("lc_a")])
    first.start()
    try:
        assert first.control is not None
        second = Launcher(name="lock_case", activation_timeout=20.0, exclusive=True)
        second.add_pkg([spec("lc_a")])
        t0 = time.monotonic()
        with pytest.raises(ControlError, match="already running"):
            second.start()
        assert time.monotonic() - t0 < 1.0
        assert second.backend is None  # no context, no node, no transition sent
        assert first.status()["lc_a"].lifecycle_state == "active"
        # a non-exclusive one runs, without a control plane (a warning says so)
        third = Launcher(name="lock_case", activation_timeout=20.0)
        third.add_pkg([spec("lc_b")])
        third.start()
        try:
            assert third.control is None
        finally:
            third.stop()
        assert first.status()["lc_a"].lifecycle_state == "active"
    finally:
        first.stop()
    again = Launcher(name="lock_case", activation_timeout=20.0, exclusive=True)
    again.add_pkg([spec("lc_a")])
    again.start()  # the lock went with the first launcher
    try:
        assert again.control is not None
    finally:
        again.stop()


def test_the_server_answers_commands_in_process() -> None:
    la = Launcher(name="serve_case", activation_timeout=20.0)
    la.add_pkg([spec("sc_a"), spec("sc_b")], depends_on={"sc_b": ["sc_a"]})
    la.start()
    try:
        server = la.control
        assert server.handle("restart", "sc_b", "").ok
        assert la.status()["sc_b"].lifecycle_state == "active"
        bad = server.handle("restart", "sc_c", "")
        assert not bad.ok and "did you mean" in bad.error
        big = server.handle("call", "sc_a.x", "x" * 70_000)
        assert not big.ok and "larger than" in big.error
        nul = server.handle("stop", "sc_a\x00", "")
        assert not nul.ok and "NUL" in nul.error
        assert not server.handle("set", "sc_a", "1").ok  # COMPONENT.FIELD expected
        assert server.handle("stop", "sc_b", "").ok
        assert wait_until(lambda: server.state_msg().components[1].lifecycle_state
                          == "inactive", 5)
        msg = server.state_msg()
        assert msg.system == "serve_case" and msg.mode == "threads"
        assert [c.name for c in msg.components] == ["sc_a", "sc_b"]
        assert server.handle("shutdown", "", "").ok
        assert la._stop_requested.is_set()
    finally:
        la.stop()
    assert la.control is None


def test_a_restart_command_honours_and_bounds_its_wait_time() -> None:
    """Regression: the restart verb dropped ``wait_time`` (a share's cross-host restart
    from a fallback or event sends it there), restarting at once."""
    la = Launcher(name="wait_case", activation_timeout=20.0)
    la.add_pkg([spec("wc_a")])
    la.start()
    try:
        server = la.control
        for bad, why in (('{"wait_time": -1}', "wait_time"), ('{"wait_time": 1e9}', "wait_time"),
                         ('{"wait_time": NaN}', "wait_time"), ('{"wait": 1}', "only"),
                         ("[1]", "only"), ("{", "not JSON")):
            res = server.handle("restart", "wc_a", bad)
            assert not res.ok and why in res.error, (bad, res.error)
        assert not server.handle("stop", "wc_a", '{"wait_time": 1}').ok
        assert la.status()["wc_a"].lifecycle_state == "active"  # nothing was done
        t0 = time.monotonic()
        res = server.handle("restart", "wc_a", '{"wait_time": 1.5}')
        took = time.monotonic() - t0
        assert res.ok, res.error
        assert took >= 1.5
        assert la.status()["wc_a"].lifecycle_state == "active"
    finally:
        la.stop()
