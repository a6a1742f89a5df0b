"""Python-API fallbacks in processes mode: run where they can, refused by name, never lost."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from sugarcoat.core import Action, ComponentFallbacks, Fallback
from sugarcoat.errors import LaunchError
from sugarcoat.launch import Launcher
from sugarcoat.launch.description import describe_component
from tests.upstream.comps import BrokenUntilFixed, MarkConfig

REPO = Path(__file__).resolve().parents[2]


def test_a_python_callable_fallback_is_refused_at_add_pkg_by_name() -> None:
    comp = BrokenUntilFixed("fb_refused")
    comp.fallbacks = ComponentFallbacks(
        on_component_fail=Fallback(comp.restart),
        on_algorithm_fail=Fallback([comp.restart, lambda: True]),
    )
    la = Launcher()
    with pytest.raises(LaunchError) as ei:
        la.add_pkg(components=[comp], multiprocessing=True)
    text = str(ei.value)
    assert "on_algorithm_fail[1]" in text and "fb_refused" in text and "threads" in text
    Launcher().add_pkg(components=[comp], multiprocessing=False)  # fine in threads mode


def test_describable_levels_are_kept_and_python_giveup_stays_in_the_launcher() -> None:
    comp = BrokenUntilFixed("fb_described")
    giveup = Fallback(lambda: print("gave up"))
    comp.fallbacks = ComponentFallbacks(
        on_component_fail=Fallback([Action(method=comp.fix, args=("positional",),
                                           kwargs={"times": 2}), comp.restart],
                                   max_retries=2),
        on_system_fail=Fallback(comp.stop),
        on_giveup=giveup,
    )
    spec = describe_component(comp)
    assert spec.fallbacks == {
        "on_component_fail": {"do": [{"method": "fix", "kwargs": {"note": "positional",
                                                                    "times": 2}}, "restart"],
                              "max_retries": 2},
        "on_system_fail": {"do": "stop", "max_retries": None},
    }
    assert spec.fallbacks_obj.on_giveup is giveup  # the launcher runs it on give-up


@pytest.mark.ros
def test_fallback_with_arguments_runs_in_the_component_process(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("PYTHONPATH", str(REPO))
    mark = tmp_path / "fixed.txt"
    comp = BrokenUntilFixed("fb_runs_remote", config=MarkConfig(loop_rate=10.0,
                                                                 mark=str(mark)))
    comp.fallbacks = ComponentFallbacks(on_component_fail=Fallback(
        Action(method=comp.fix, args=("by fallback",)), max_retries=3))
    la = Launcher(activation_timeout=30.0)
    la.add_pkg(components=[comp], multiprocessing=True)
    try:
        la.start()
        deadline = time.monotonic() + 20.0
        while not mark.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        note, times, pid = mark.read_text().split(" ")[-3:] if mark.exists() else ("", "", "")
        assert mark.exists() and note == "fallback" and times == "1"
        assert int(pid) != os.getpid() and int(pid) == la.pids()["fb_runs_remote"]
    finally:
        la.stop()
