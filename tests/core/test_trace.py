"""Traces: ring buffer, JSON-lines sink, thread safety, JSON conversion (pure)."""

from __future__ import annotations

import array
import json
import threading

import numpy as np
from std_msgs.msg import Float32

from sugarcoat.core.trace import ActionOutcome, TraceRecord, TraceRecorder, TraceSink, to_jsonable


def rec(i: int, ok: bool = True) -> TraceRecord:
    return TraceRecord(f"ev{i % 3}", 1000.0 + i, {"/b.data": float(i)},
                       (ActionOutcome("log", ok, "" if ok else "boom", 0.001),), "monitor", 1e-4)


def test_ring_keeps_the_last_n_and_counts_all():
    r = TraceRecorder(maxlen=5)
    for i in range(12):
        r.record(rec(i))
    assert len(r) == 5 and r.total == 12
    assert [x.time for x in r.records()] == [1007.0, 1008.0, 1009.0, 1010.0, 1011.0]
    assert all(x.event == "ev0" for x in r.records("ev0"))
    r.clear()
    assert len(r) == 0 and r.total == 12


def test_record_ok_and_dict():
    good, bad = rec(1), rec(2, ok=False)
    assert good.ok and not bad.ok
    d = bad.to_dict()
    assert d["actions"] == [{"action": "log", "ok": False, "message": "boom", "duration": 0.001}]
    assert d["ok"] is False and d["values"] == {"/b.data": 2.0}


def test_sink_writes_json_lines(tmp_path):
    path = tmp_path / "deep" / "trace.jsonl"
    sink = TraceSink(path)
    r = TraceRecorder(sink=sink)
    for i in range(3):
        r.record(rec(i))
    sink.close()
    r.record(rec(9))  # after close: ignored, no error
    lines = [json.loads(x) for x in path.read_text().splitlines()]
    assert [x["event"] for x in lines] == ["ev0", "ev1", "ev2"]
    with TraceSink(path) as again:  # appends
        again.write(rec(5))
    assert len(path.read_text().splitlines()) == 4


def test_thread_safe_recording_and_wait_for():
    r = TraceRecorder(maxlen=10_000)

    def work(base: int) -> None:
        for i in range(500):
            r.record(rec(base + i))

    threads = [threading.Thread(target=work, args=(k * 1000,)) for k in range(4)]
    for t in threads:
        t.start()
    assert r.wait_for(2000, timeout=10)
    for t in threads:
        t.join()
    assert r.total == 2000 and len(r) == 2000
    assert not r.wait_for(2001, timeout=0.01)


def test_listeners_and_failing_listener():
    r = TraceRecorder()
    seen = []
    r.add_listener(lambda x: 1 / 0)
    r.add_listener(seen.append)
    r.record(rec(0))
    assert len(seen) == 1


def test_to_jsonable():
    value = {"np": np.array([1.5, 2.0]), "scalar": np.float32(0.5), "arr": array.array("f", [1.0]),
             "bytes": b"\x01\x02", "msg": Float32(data=2.0), "nan": float("nan"), "t": (1, 2)}
    out = to_jsonable(value)
    json.dumps(out)
    assert out == {"np": [1.5, 2.0], "scalar": 0.5, "arr": [1.0], "bytes": "0102",
                   "msg": {"data": 2.0}, "nan": "nan", "t": [1, 2]}


def test_values_are_bounded_copies_with_a_marker_and_the_original_size():
    from sensor_msgs.msg import Image

    from sugarcoat.core.trace import MAX_VALUE_CHARS, MAX_VALUE_ITEMS

    big = "y" * 20_000_000
    img = Image(height=10, width=10, encoding="rgb8", step=30)
    img.data = bytes(300)
    r = TraceRecord("e", 1.0, {"/s.data": big, "/l": list(range(1000)), "/a": np.zeros(5000),
                               "/b": b"z" * 10_000, "/img": img, "/f": 2.5, "/n": float("nan"),
                               "/small": [1, 2]},
                    (ActionOutcome("log", False, "m" * 5_000_000),))
    v = r.values
    assert v["/s.data"].startswith("y" * MAX_VALUE_CHARS)
    assert v["/s.data"].endswith("…[truncated: 20000000 chars]")
    assert len(v["/l"]) == MAX_VALUE_ITEMS + 1 and v["/l"][-1] == "…[truncated: 1000 items]"
    assert v["/a"] == "…[truncated: array 5000 of 5000 items]"
    assert v["/b"] == "…[truncated: 10000 bytes]"
    assert v["/img"]["height"] == 10 and "truncated" in str(v["/img"]["data"])
    assert v["/f"] == 2.5 and v["/small"] == [1, 2]
    assert r.actions[0].message.endswith("…[truncated: 5000000 chars]")
    line = json.dumps(r.to_dict())
    assert len(line) < 16 * 1024
    assert "img" not in {type(x).__name__ for x in v.values()}  # no message kept alive


def test_ring_is_bounded_by_bytes_too():
    r = TraceRecorder(maxlen=1000, max_bytes=50_000)
    for i in range(200):
        r.record(TraceRecord("e", float(i), {"/s": "x" * 2000}))
    assert r.total == 200 and r.ring_bytes <= 50_000
    assert 10 <= len(r) < 60, len(r)
    assert r.records()[-1].time == 199.0
    r.clear()
    assert r.ring_bytes == 0


def test_ring_counts_an_upper_bound_of_the_json_without_serialising():
    """The hot path (a recorder with no sink) makes no JSON line; the size the ring counts
    is never below the line's real length (unicode, control characters, nested values,
    bytes, non-finite floats); a value the bound does not know falls back to the line."""
    records = [
        TraceRecord("p1", 1.7e9, {"/p1.data": 12345.678}, (ActionOutcome("add", True, "True"),),
                    "p1_monitor", 1e-4),
        TraceRecord("é\x01\"ev", -1e-300, {
            "/a": "☃\U0001F600\n\x00\\" * 50, "/b": [1, 2.5, None, True, "x", -2.2e-308],
            "/c": {"k\u2028": b"\x00\xff" * 30, "d": {"e": [[-10**18]]}},
            "/n": float("nan"), "/m": float("-inf")},
            (ActionOutcome("a\u00e9", False, "err\x02" * 300, 1.0), ActionOutcome("b", True)),
            "own\u00ff", float("inf")),
        TraceRecord("e", 0.0),
        TraceRecord("e", 1.0, {"/big": 10**30, "/arr": np.arange(3)}),
    ]
    for rec in records:
        r = TraceRecorder()
        r.record(rec)
        exact = len(json.dumps(rec.to_dict(), sort_keys=True))
        assert exact <= r.ring_bytes < exact + 1024, (rec.event, exact, r.ring_bytes)
    assert records[0]._line is None and records[2]._line is None  # never serialised
    line = records[0].json_line()
    assert line is records[0].json_line() == json.dumps(records[0].to_dict(), sort_keys=True)


def test_the_json_line_is_made_once_for_every_recorder_and_the_sink(tmp_path):
    path = tmp_path / "t.jsonl"
    with TraceSink(path) as sink:
        shared = TraceRecorder(sink=sink)
        own = TraceRecorder()
        own.add_listener(shared.record)
        rec = TraceRecord("e", 1.0, {"/x": 1.5})
        own.record(rec)
        line = rec._line
        assert line is not None and shared.ring_bytes == len(line) <= own.ring_bytes
    assert path.read_text().splitlines() == [line]
