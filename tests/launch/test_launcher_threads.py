"""Threads mode: real lifecycle nodes in this process, real DDS."""

from __future__ import annotations

import os
import threading

import pytest

from sugarcoat.errors import ActivationTimeoutError, DependencyCycleError, LaunchError
from sugarcoat.launch.launcher import Launcher
from tests.launch.helpers import first, read_records, spec, wait_until

pytestmark = pytest.mark.ros


@pytest.fixture
def launcher():
    made: list[Launcher] = []

    def make(**kw):
        made.append(Launcher(**kw))
        return made[-1]

    yield make
    for la in made:
        la.stop()


def test_three_components_active_in_dependency_order(launcher):
    la = launcher(activation_timeout=10.0)
    la.add_pkg([spec("c3"), spec("c1", activate_delay=0.2), spec("c2")],
               depends_on={"c3": ["c1", "c2"]})
    la.start()
    status = la.status()
    assert {n: s.lifecycle_state for n, s in status.items()} == dict.fromkeys(
        ["c3", "c1", "c2"], "active")
    assert all(s.pid == os.getpid() and s.mode == "threads" for s in status.values())
    times = la.activation_times
    assert times["c1"] <= times["c3"] and times["c2"] <= times["c3"]
    result = la.stop()
    assert result.exit_code == 0 and result.unclean == []
    assert {s.lifecycle_state for s in la.status().values()} == {"down"}


def test_order_observed_in_transition_callbacks(launcher, tmp_path):
    rec = tmp_path / "rec.jsonl"
    la = launcher()
    la.add_pkg([spec("late", record=str(rec)), spec("mid", record=str(rec)),
                spec("early", activate_delay=0.15, record=str(rec))],
               depends_on={"late": ["mid"], "mid": ["early"]})
    la.start()
    r = read_records(rec)
    # configure runs for all at once; activation follows the chain
    assert first(r, "early", "activate", "end") <= first(r, "mid", "activate", "begin")
    assert first(r, "mid", "activate", "end") <= first(r, "late", "activate", "begin")
    assert first(r, "late", "configure", "begin") < first(r, "early", "activate", "end")
    la.stop()
    r = read_records(rec)
    assert first(r, "late", "shutdown", "end") <= first(r, "mid", "deactivate", "end")
    assert first(r, "mid", "shutdown", "end") <= first(r, "early", "deactivate", "end")


def test_activation_timeout_names_component_and_state(launcher):
    la = launcher(activation_timeout=0.6)
    la.add_pkg([spec("ok"), spec("slow", activate_delay=3.0), spec("after")],
               depends_on={"after": ["slow"]})
    with pytest.raises(ActivationTimeoutError) as info:
        la.start()
    assert info.value.component == "slow"
    assert info.value.state == "activating"
    assert "slow" in str(info.value) and "after" in str(info.value)
    # everything started was shut down
    assert all(s.lifecycle_state == "down" for s in la.status().values())


def test_failed_configure_is_a_launch_error(launcher):
    la = launcher()
    la.add_pkg([spec("bad", fail_configure=True)])
    with pytest.raises(LaunchError, match="'bad' failed to configure"):
        la.start()


def test_cycle_fails_before_anything_starts(launcher):
    la = launcher()
    la.add_pkg([spec("a"), spec("b")], depends_on={"a": ["b"], "b": ["a"]})
    with pytest.raises(DependencyCycleError) as info:
        la.start()
    assert set(info.value.cycle) == {"a", "b"}
    assert la.backend is None


def test_only_chosen_components_activated(launcher):
    la = launcher()
    la.add_pkg([spec("a"), spec("b"), spec("c")], activate_all_components_on_start=False,
               components_to_activate_on_start=["b"], depends_on={"b": ["a"]})
    la.start()
    states = {n: s.lifecycle_state for n, s in la.status().items()}
    assert states == {"a": "active", "b": "active", "c": "inactive"}


def test_callback_exception_does_not_kill_the_executor(launcher):
    la = launcher()
    la.add_pkg([spec("boom", raise_in_timer=True), spec("calm")])
    la.start()
    node = la.backend.nodes["boom"]
    assert wait_until(lambda: node.timer_calls >= 3, 5.0)
    assert wait_until(lambda: la.status()["boom"].errors >= 3, 5.0)
    spinning = [t for t in la.backend.pool.threads if t.is_alive()]
    assert len(spinning) == len(la.backend.pool.threads)
    assert la.status()["calm"].lifecycle_state == "active"


def test_internal_events_stop_and_start(launcher):
    from sugarcoat.protocol.events import InternalEvent

    la = launcher()
    la.add_pkg([spec("x")])
    la.start()
    la._queue.put(InternalEvent("stop", "x"))
    assert wait_until(lambda: la.status()["x"].lifecycle_state == "inactive", 5.0)
    la._queue.put(InternalEvent("restart", "x"))
    assert wait_until(lambda: la.status()["x"].lifecycle_state == "active", 5.0)


def test_request_shutdown_ends_bringup(launcher):
    la = launcher()
    la.add_pkg([spec("x")])
    out = {}
    th = threading.Thread(target=lambda: out.setdefault("r", la.bringup()))
    th.start()
    assert wait_until(lambda: la.backend is not None
                      and la.status()["x"].lifecycle_state == "active", 10.0)
    la.request_shutdown()
    th.join(10.0)
    assert not th.is_alive()
    assert out["r"].exit_code == 0 and out["r"].reason == "stopped"


def test_build_error_names_component_and_leaks_nothing(launcher):
    from sugarcoat.launch.description import ComponentSpec

    la = launcher()
    la.add_pkg([spec("fine"), ComponentSpec("broken", "tests.launch.components:TestNode",
                                            kwargs={"no_such_kwarg": 1})])
    with pytest.raises(LaunchError, match="cannot build component 'broken'") as info:
        la.start()
    assert info.value.path == "components.broken"
    assert not [t for t in threading.enumerate() if t.name.startswith("sugar-spin-")]


def _ipc_pair(launcher, **kw):
    from sugarcoat.launch.description import ComponentSpec

    topic = {"name": "ipc/count", "msg_type": "Int32", "qos_profile": {"depth": 100}}
    la = launcher(**kw)
    la.add_pkg([
        ComponentSpec(name="ipc_src", component_type="tests.launch.ipc_components:IpcSource",
                      outputs=[topic]),
        ComponentSpec(name="ipc_sink", component_type="tests.launch.ipc_components:IpcSink",
                      inputs=[topic]),
    ], depends_on={"ipc_src": ["ipc_sink"]})
    la.start()
    return la, la.backend.nodes["ipc_src"], la.backend.nodes["ipc_sink"]


def _delivered(src, sink, n=30):
    assert wait_until(lambda: len(sink.got) >= n, timeout=10.0)
    with src.lock, sink.lock:
        return list(src.sent), list(sink.got)


def test_component_to_component_in_process_by_default(launcher):
    la, src, sink = _ipc_pair(launcher)
    sent, got = _delivered(src, sink)
    first = sent.index(got[0])  # the sink saw every message from its first on, once
    assert all(g is s for g, s in zip(got, sent[first:], strict=False))  # not serialized
    assert [m.data for m in got] == list(range(first, first + len(got)))
    local = src.publishers_dict[src.outputs[0].name].local
    assert local is not None and local.via_dds == 0 and local.in_process >= len(got)


def test_intra_process_false_keeps_dds(launcher):
    la, src, sink = _ipc_pair(launcher, intra_process=False)
    sent, got = _delivered(src, sink)
    assert src.publishers_dict[src.outputs[0].name].local is None
    assert not any(g is s for g in got for s in sent)  # each one deserialized
    first = got[0].data
    assert [m.data for m in got] == list(range(first, first + len(got)))


def test_intra_process_must_be_a_bool():
    with pytest.raises(LaunchError, match="intra_process") as info:
        Launcher(intra_process="yes")
    assert info.value.path == "launch.intra_process"
