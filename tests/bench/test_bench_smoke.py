"""Smoke tests of the benchmarks: they run and produce CORRECT results — never timing.

Each test runs in its own interpreter (``bench.common.isolate_ros()`` claims a ROS domain
there, nothing leaks into the test process): the ``--quick`` mode where it is short
enough, else a reduced form of the same code (fewer components, shorter windows). They
assert events fired, components ACTIVE, the ``ratio:`` line printed. Run serially on one
xdist worker (group ``bench``): the benchmarks load the 2 cores.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.xdist_group("bench")]


def _run(args: list[str], timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True,
                          timeout=timeout, check=False)


def _snippet(code: str, timeout: float = 60.0) -> dict:
    """Run ``code`` (it must print one JSON line last) in a fresh interpreter."""
    proc = _run(["-c", "from bench.common import isolate_ros\nisolate_ros()\n"
                 + textwrap.dedent(code)], timeout)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _last_line(out: str) -> str:
    lines = [ln for ln in out.splitlines() if ln.strip()]
    return lines[-1] if lines else ""


def test_p1_quick_mode_fires_both_paths():
    proc = _run(["-m", "bench.p1_event_latency", "--quick", "--no-save"], timeout=60)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert _last_line(proc.stdout).startswith("ratio: ")
    for path in ("single", "events", "component", "monitor"):
        assert f"{path:9s} n=300 " in proc.stdout  # every message reached every path
    assert "WRONG RESULTS" not in proc.stdout


def test_p2_reduced_events_fire_through_dds_and_inject():
    r = _snippet("""
        import json, rclpy
        from rclpy.context import Context
        from bench.p2_monitor_cost import _one_case
        ctx = Context(); rclpy.init(context=ctx)
        notes = []
        out = {}
        for n in (10, 1000):
            cpu, inj, ok = _one_case(ctx, n, 10_000, 200.0, 1, notes)
            out[n] = [len(cpu), len(inj), ok]
        ctx.try_shutdown()
        print(json.dumps({"out": out, "notes": notes}))
    """)
    for n, (n_cpu, n_inj, ok) in r["out"].items():
        assert ok, (n, r["notes"])
        assert n_cpu >= 1 and n_inj == 10_000


def test_p3a_quick_mode_all_active():
    proc = _run(["-m", "bench.p3a_bringup_threads", "--quick", "--no-save"], timeout=60)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "not all ACTIVE" not in proc.stdout
    assert _last_line(proc.stdout).startswith("ratio: ")


def test_p3b_reduced_all_active_and_discovered():
    r = _snippet("""
        import json
        from bench.p3b_bringup_processes import ours_bringup, raw_bringup
        _, ok_ours, states = ours_bringup(3, "smoke")
        _, ok_raw = raw_bringup(3, "smoke")
        print(json.dumps({"ours": ok_ours, "raw": ok_raw, "states": states}))
    """)
    assert r["ours"], r["states"]
    assert r["raw"]


def test_p4_reduced_recovers_after_kill_and_hang():
    r = _snippet("""
        import json
        from bench.p4_recovery import measure_range
        notes = []
        fig, ok = measure_range("LOCALHOST", 1, 1, 2, notes, modes=("on",))
        print(json.dumps({"ok": ok, "fig": fig, "notes": notes}))
    """, timeout=120)
    fig = r["fig"]
    assert r["ok"], r["notes"]
    for key in ("cold_active", "cold_data", "kill_active", "kill_data", "hang_active",
                "hang_data"):
        assert len(fig[key]) == 1, (key, r["notes"])
    assert len(fig["raw_publisher_spawn"]) == 2 and len(fig["raw_service_after_kill"]) == 1
    assert set(fig["ratios"]) == {"kill_active", "kill_data", "hang_active", "hang_data"}
    assert fig["via_spare"] == [1.0, 1.0], r["notes"]  # the kill and the hang: the spare's
    assert len(fig["kill_steps"]) == 1 and len(fig["kill_steps"][0]) == 10
    assert [len(g) for g in fig["go"]] == [3, 3]  # (spare age, go → ACTIVE, go → data)


def test_p7_reduced_images_reach_the_sink():
    r = _snippet("""
        import json, os, tempfile
        from pathlib import Path
        os.environ["PYTHONPATH"] = str(Path.cwd())
        from bench.p7_large_messages import dora, ours
        tmp = tempfile.mkdtemp()
        counts = {}
        lat, cpu = ours(5.0, "processes", "auto", tmp, counts=counts)
        mine = f"sugarcoat-{os.getuid()}-{os.getpid()}-"
        left = [n for n in os.listdir("/dev/shm") if n.startswith(mine)]
        d = dora(2.0, tmp)
        print(json.dumps({"ours": len(lat), "dora": None if d is None else len(d[0]),
                          "counts": counts, "left": left}))
    """, timeout=120)
    assert r["ours"] >= 10  # 30 Hz for 5 s from start(), minus discovery (up to ~3 s)
    c = r["counts"]  # the sink got through shared memory what the source sent that way
    # (each writes its counters when it is deactivated: the sink may go first, a message
    # or two earlier)
    assert c["shared_memory"] >= 10 and 0 <= c["shared_memory"] - c["sink_delivered"] <= 3, c
    assert c["sink_overrun"] == 0 and c["sink_refused"] == 0, c
    assert r["left"] == []  # the launcher removed its shared-memory directory
    assert r["dora"] is None or r["dora"] >= 10


def test_p5_quick_mode_validates():
    proc = _run(["-m", "bench.p5_validate", "--quick", "--no-save"], timeout=60)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert _last_line(proc.stdout).startswith("ratio: ")


def test_p6_reduced_idle_system_active():
    r = _snippet("""
        import json
        from bench.p6_idle_cpu import idle_cpu
        total, own, ok, states = idle_cpu(False, 1.0)
        print(json.dumps({"ok": ok, "total": total, "states": states}))
    """)
    assert r["ok"], r["states"]
    assert r["total"] >= 0.0


def test_report_renders_full_over_quick(tmp_path):
    from bench.report import load_results, render_table, write_doc

    base = {"id": "P9", "what": "x", "command": "python -m bench.x", "unit": "s",
            "ours": {"median": 2.0, "p99": 3.0}, "baseline": {"median": 1.0, "p99": 1.0},
            "ratio": 2.0, "goal": "≤ 1.5×", "met": False, "correct": True,
            "date": "2026-12-13T10:00:00+00:00", "machine": "m"}
    (tmp_path / "P9.json").write_text(json.dumps(base))
    (tmp_path / "P9-quick.json").write_text(json.dumps(
        base | {"quick": True, "ratio": 1.0, "met": True, "date": "2026-12-13T11:00:00+00:00"}))
    results = load_results(tmp_path)
    assert results["P9"]["ratio"] == 2.0  # the full run wins over a later quick run
    table = render_table(results)
    assert "| P9 | x |" in table and "**no**" in table
    doc = tmp_path / "perf.md"
    doc.write_text("# P\n\nintro\n\n<!-- bench-table:start -->\nold\n<!-- bench-table:end -->\n"
                   "\nanalysis\n")
    write_doc(table, doc)
    text = doc.read_text()
    assert "old" not in text and "| P9 |" in text and text.endswith("analysis\n")


def test_run_all_rejects_unknown_ids():
    proc = _run(["-m", "bench.run_all", "--quick", "--only", "P42"], timeout=30)
    assert proc.returncode == 2 and "unknown benchmark ids" in proc.stderr


def test_p7_conversion_measures_the_wire_and_the_setter():
    """The conversion probe reads rclpy's own serialization (XCDR1 little-endian, 921,652
    bytes with the frame id "camera") and what rosidl's setter does with an array."""
    r = _snippet("""
        import json
        from bench.p7_conversion import inproc
        print(json.dumps(inproc(2)))
    """)
    assert r["encapsulation"] == "00 01 00 00"
    assert r["serialized_bytes"] == 921652  # 4 bytes more than P7's (no frame id)
    assert r["array kept without copy (checks off)"] is False
    assert r["array kept without copy (check_fields=True)"] is True
    assert r["serialize_message"].endswith("faults/call)")
