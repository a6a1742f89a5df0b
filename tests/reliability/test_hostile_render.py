"""Hostile data reaching the terminal, and hostile sizes reaching the planner and errors.

- topic data and file content are never rich markup (issue 11 item 3): a String ``[/]``
  on a watched topic, in the live table of a real ``sugar run --live``, and a condition
  with markup in ``--dry-run``;
- values shown by ``sugar run`` are cut with a marker and their size (item 4);
- errors never print a huge repr (item 12);
- planning is linear (item 13): the CPU time of planning 20,000 components against
  10,000, by ratio, never by wall clock.
"""

from __future__ import annotations

import gc
import io
import os
import time
from pathlib import Path
from typing import Any

from rich.console import Console

from sugarcoat.errors import SugarcoatError
from tests.reliability.bounded import SUGAR, run_bounded
from tests.reliability.harness import REPO

MARKUP = "[/]"


def test_dry_run_of_a_condition_with_markup(tmp_path: Path) -> None:
    system = tmp_path / "markup.yaml"
    system.write_text(
        "version: 1\nname: t\n"
        "topics:\n  alerts: {name: /alerts, type: String}\n"
        "  level: {name: /level, type: Float32}\n"
        "components:\n  b: {type: demo.battery, outputs: [level]}\n"
        "events:\n  e:\n    when: \"alerts.data == '[/]' or alerts.data == '[bold]x[/bold]'\"\n"
        "    do: [{action: log, msg: '[red]boom[/]'}]\n", encoding="utf-8")
    env = {**os.environ, "COLUMNS": "300"}  # no wrapping inside a cell
    run = run_bounded([SUGAR, "run", str(system), "--dry-run"], timeout=60, env=env)
    run.check(5.0, 1024)
    assert run.returncode == 0, run.stderr
    assert '"[/]"' in run.stdout and '"[bold]x[/bold]"' in run.stdout


class _Launcher:
    def __init__(self, phase: str) -> None:
        self.phase = phase

    def status(self) -> dict[str, Any]:
        from sugarcoat.launch.results import ComponentInfo

        return {"b": ComponentInfo(name="b", lifecycle_state="active", health="healthy",
                                   phase=self.phase)}


def test_live_table_and_event_lines_show_data_as_text_cut_with_its_size(capsys) -> None:
    from sugarcoat.cli.run import _Display

    from sugarcoat.core.trace import ActionOutcome, TraceRecord, TraceRecorder

    huge = MARKUP + "x" * 20_000_000
    shared = TraceRecorder.shared()
    shared.clear()
    try:
        shared.record(TraceRecord(event="e", time=time.time(),
                                  values={"alerts.data": huge, "list": list(range(10_000))},
                                  actions=(ActionOutcome(action="log", ok=True),)))
        display = _Display(_Launcher(MARKUP), live=False)
        out = io.StringIO()
        Console(file=out, width=200).print(display._render())
        text = out.getvalue()
        assert MARKUP in text
        assert len(text) < 5000
        display.tick()
        line = [ln for ln in capsys.readouterr().out.splitlines()
                if ln.startswith("[event] e fired: ")]
        assert len(line) == 1 and MARKUP in line[0]
        assert "<cut," in line[0]  # the trace may have cut it already: cut again, marked
        assert len(line[0]) < 400
    finally:
        shared.clear()


def test_live_run_with_markup_on_a_watched_string_topic(tmp_path: Path) -> None:
    """A real ``sugar run --live``: publish_message sends ``[/]`` on a topic an event
    watches; the table shows the value; the run neither crashes nor freezes."""
    system = tmp_path / "markup.yaml"
    system.write_text(
        "version: 1\nname: markup\n"
        "topics:\n  battery: {name: /battery_level, type: Float32}\n"
        "  alerts: {name: /markup_alerts, type: String}\n"
        "components:\n  b:\n    type: demo.battery\n    outputs: [battery]\n"
        "    config: {loop_rate: 10.0, initial_level: 10.0, drain_per_second: 0.0}\n"
        "events:\n"
        "  low:\n    when: battery.data < 20.0\n    keep_event_delay: 1.0\n"
        "    do: [{action: publish_message, topic: alerts, msg: {data: '[/]'}}]\n"
        "  seen:\n    when: \"alerts.data == '[/]'\"\n    keep_event_delay: 1.0\n"
        "    do: [{action: log, msg: 'seen ${alerts.data}'}]\n", encoding="utf-8")
    trace = tmp_path / "trace.jsonl"
    env = {**os.environ, "COLUMNS": "300"}
    run = run_bounded([SUGAR, "run", str(system), "--live", "--duration", "6", "--trace",
                       str(trace)], timeout=90, cwd=REPO, env=env)
    assert not run.timed_out, run.stderr[-3000:]
    assert run.returncode == 0, run.stderr[-3000:]
    assert "MarkupError" not in run.stderr and "Traceback" not in run.stderr
    assert '"[/]"' in trace.read_text(encoding="utf-8")
    assert "[/]" in run.stdout
    assert "markup: stopped" in run.stdout


def test_error_reprs_are_capped() -> None:
    err = SugarcoatError("bad", path="x", expected="a small int", got=10**400)
    assert len(str(err)) < 200 and "<cut, 401 chars>" in str(err)
    huge = SugarcoatError("bad", got=10**5000)  # past Python's int-to-str limit
    assert "an integer of about 5001 digits" in str(huge)
    assert len(huge.to_dict()["got"]) < 100


def _plan_cpu(n: int, tmp_path: Path) -> float:
    from sugarcoat.launch.ordering import DependencyGraph
    from sugarcoat.system.build import make_plan
    from sugarcoat.system.validate import validate_file

    path = tmp_path / f"big{n}.yaml"
    rows = [f"  c{i}: {{type: demo.battery{f', depends_on: [c{i - 1}]' if i % 10 else ''}}}"
            for i in range(n)]
    path.write_text("version: 1\nname: big\ncomponents:\n" + "\n".join(rows) + "\n",
                    encoding="utf-8")
    model = validate_file(path).model
    assert model is not None
    best = float("inf")
    for _ in range(5):
        gc.collect()
        gc.disable()  # the cyclic GC's full passes grow with the heap: not planning's cost
        t0 = time.process_time()
        plan = make_plan(model)
        graph = DependencyGraph(list(model.components),
                                {k: c.depends_on for k, c in model.components.items()})
        active: set[str] = set()
        for name in graph.order():
            assert graph.ready_to_activate(name, active)
            active.add(name)
        graph.subset(active).levels()
        best = min(best, time.process_time() - t0)
        gc.enable()
    assert sum(len(w) for w in plan.waves) == n
    return best


def test_planning_is_linear(tmp_path: Path) -> None:
    """Was quadratic (20,000 components: 14 s). Four times the components, about four
    times the CPU time (measured 3-7 on the loaded 2-core machine; 24 before the fix):
    a ratio under 10 (quadratic would be 16)."""
    small = _plan_cpu(5_000, tmp_path)
    big = _plan_cpu(20_000, tmp_path)
    assert big / small < 10.0, f"5k: {small:.3f} s, 20k: {big:.3f} s"


def test_dry_run_of_20000_components(tmp_path: Path) -> None:
    rows = [f"  c{i}: {{type: demo.battery{f', depends_on: [c{i - 1}]' if i % 10 else ''}}}"
            for i in range(20_000)]
    path = tmp_path / "big.yaml"
    path.write_text("version: 1\nname: big\ncomponents:\n" + "\n".join(rows) + "\n",
                    encoding="utf-8")
    run = run_bounded([SUGAR, "run", str(path), "--dry-run"], timeout=120)
    run.check(8.0, 1024)
    assert run.returncode == 0
    assert run.stdout.count("demo.battery") == 20_000
