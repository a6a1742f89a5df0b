"""P7: large messages — a 640×480 RGB Image at 30 Hz from one component to another.

Latency from publish to the subscriber's callback (p50/p99, ms; wall clock: same host) and
CPU (% of one core, both processes together), for, in the same run:

- **ours**: two component processes started by a Launcher (processes mode, the transport
  of ``sugarcoat.launch.transport``, shared-memory delivery of ``sugarcoat.io.shm_delivery``),
  ``bench._components.ImageSource`` → ``ImageSink``; the source's counters say how its
  publishes went (the run is wrong when none went through shared memory);
- **ours, through DDS**: the same with ``shm_delivery=False`` (``launch.shm_delivery:
  false``: through the participants, on our transport profile);
- **ours, middleware defaults**: ``Launcher(transport="default", shm_delivery=False)``;
- **ours, threads mode**: both components in one process (reported, item "threads"), with
  in-process delivery (``launch.intra_process: true``, the default: the subscriber gets
  the message object, no serialization) and without it (``false``: through the one
  participant, serialized), in the same run;
- **raw rclpy** with default settings: a bare publisher process and a bare subscriber
  process (the same message, the same rate);
- **dora-rs 1.1** (``dora run``, from the ``bench`` extra): a Python source node sends the
  same 921,600 bytes as an Arrow ``uint8`` array to a Python sink node.

Goal: our p50 ≤ 2× dora-rs's. ``ratio`` = ours / dora p50.

    python -m bench.p7_large_messages [--quick]
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from bench.common import BenchResult, emit, isolate_ros, parse_args, stats

__all__ = ["main"]

_CLK = os.sysconf("SC_CLK_TCK")


def _cpu_seconds(pids: list[int]) -> float:
    """utime + stime of ``pids`` and their descendants (s)."""
    from sugarcoat.testing import descendants

    total = 0.0
    for pid in set(pids) | {d for p in pids for d in descendants(p)}:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / _CLK
        except (OSError, IndexError, ValueError):
            pass
    return total


def _summary(lat: list[float], cpu: float | None, warm: int) -> dict[str, Any]:
    vals = lat[warm:]
    s = stats(vals)
    return {"n": s.n, "p50": s.median, "p99": s.p99, "min": s.min, "cpu_pct": cpu}


def ours(seconds: float, mode: str, transport: str, tmp: str, intra_process: bool = True,
         counts: dict[str, int] | None = None, shm: bool = True) -> tuple[list[float], float]:
    """Latencies (ms) and CPU (% of a core) of ImageSource → ImageSink under a Launcher;
    ``counts`` gets how the source's publishes went (``in_process`` / ``shared_memory`` /
    ``via_dds``) and, with shared-memory delivery, the sink's counters (``sink_*``)."""
    from sugarcoat.launch import Launcher
    from sugarcoat.launch.description import ComponentSpec

    out = os.path.join(tmp, f"ours-{mode}-{transport}-{intra_process}-{shm}.json")
    src_out = out[:-5] + "-source.json"
    topic = {"name": "p7/image", "msg_type": "Image"}
    specs = [
        ComponentSpec(name="p7_source", component_type="bench._components:ImageSource",
                      outputs=[topic], config={"loop_rate": 30.0, "out_file": src_out}),
        ComponentSpec(name="p7_sink", component_type="bench._components:ImageSink",
                      inputs=[topic], config={"out_file": out}),
    ]
    la = Launcher(activation_timeout=60.0, name=f"p7_{mode}", transport=transport,
                  intra_process=intra_process, shm_delivery=shm)
    la.add_pkg(specs, multiprocessing=mode == "processes")
    la.start()
    try:
        pids = [p for p in (i.pid for i in la.status().values()) if p] or [os.getpid()]
        c0, t0 = _cpu_seconds(pids), time.monotonic()
        time.sleep(seconds)
        cpu = 100.0 * (_cpu_seconds(pids) - c0) / (time.monotonic() - t0)
    finally:
        la.stop()
    got = json.loads(Path(out).read_text())
    if counts is not None:
        if os.path.exists(src_out):  # absent: no wrapper, every publish went to DDS
            counts.update(json.loads(Path(src_out).read_text()))
        counts.update({f"sink_{k}": v for k, v in got["shm"].items()})
    return got["latencies"], cpu


_RAW_PUB = r"""
import time, rclpy
from sensor_msgs.msg import Image
rclpy.init()
node = rclpy.create_node("p7_raw_source")
pub = node.create_publisher(Image, "p7_raw/image", 10)
img = Image(height=480, width=640, encoding="rgb8", step=640 * 3)
img.data = bytes(640 * 480 * 3)
def tick():
    img.header.stamp.sec, img.header.stamp.nanosec = divmod(time.time_ns(), 1_000_000_000)
    pub.publish(img)
node.create_timer(1 / 30, tick)
try:
    rclpy.spin(node)
except BaseException:
    pass
"""

_RAW_SUB = r"""
import json, sys, time, rclpy
from sensor_msgs.msg import Image
rclpy.init()
node = rclpy.create_node("p7_raw_sink")
lat = []
def got(m):
    sent = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
    lat.append((time.time_ns() - sent) / 1e6)
node.create_subscription(Image, "p7_raw/image", got, 10)
span = float(sys.argv[1])
end = time.monotonic() + span + 10
first = None
while time.monotonic() < end and (first is None or time.monotonic() < first + span):
    rclpy.spin_once(node, timeout_sec=0.05)
    if first is None and lat:
        first = time.monotonic()
print(json.dumps(lat), flush=True)
"""


def raw(seconds: float, env: dict[str, str]) -> tuple[list[float], float]:
    """Bare rclpy processes with the middleware's defaults."""
    sub = subprocess.Popen([sys.executable, "-c", _RAW_SUB, str(seconds)], env=env,  # noqa: S603
                           stdout=subprocess.PIPE, text=True)
    pub = subprocess.Popen([sys.executable, "-c", _RAW_PUB], env=env)  # noqa: S603
    try:
        time.sleep(1.5)
        c0, t0 = _cpu_seconds([sub.pid, pub.pid]), time.monotonic()
        time.sleep(seconds * 0.8)
        cpu = 100.0 * (_cpu_seconds([sub.pid, pub.pid]) - c0) / (time.monotonic() - t0)
        text, _ = sub.communicate(timeout=seconds + 30)
    finally:
        pub.terminate()
        pub.wait(timeout=5)
        if sub.poll() is None:
            sub.kill()
    return json.loads(text.strip().splitlines()[-1]), cpu


_DORA_SRC = r"""
import time, numpy as np, pyarrow as pa
from dora import Node
node = Node()
buf = np.zeros(640 * 480 * 3, dtype=np.uint8)
for event in node:
    if event["type"] == "INPUT":
        buf[:8] = np.frombuffer(np.int64(time.time_ns()).tobytes(), dtype=np.uint8)
        node.send_output("image", pa.array(buf))
"""

_DORA_SINK = r"""
import json, os, time, numpy as np
from dora import Node
node = Node()
lat = []
end = None
for event in node:
    if event["type"] == "INPUT":
        a = event["value"].to_numpy(zero_copy_only=False)
        lat.append((time.time_ns() - int(np.frombuffer(a[:8].tobytes(), dtype=np.int64)[0])) / 1e6)
        end = end or time.monotonic() + float(os.environ["P7_SECONDS"])
        if time.monotonic() >= end:
            break
    elif event["type"] == "STOP":
        break
with open(os.environ["P7_OUT"], "w") as fh:
    json.dump(lat, fh)
"""


def dora(seconds: float, tmp: str) -> tuple[list[float], float] | None:
    """dora-rs 1.1 Python nodes (``dora run``); None when dora is not installed."""
    exe = Path(sys.executable).with_name("dora")
    tool = str(exe) if exe.exists() else shutil.which("dora")
    if not tool:
        return None
    d = Path(tmp) / "dora"
    d.mkdir(exist_ok=True)
    (d / "src.py").write_text(_DORA_SRC)
    (d / "sink.py").write_text(_DORA_SINK)
    out = d / "lat.json"
    (d / "flow.yml").write_text(
        "nodes:\n"
        "  - id: src\n    path: src.py\n    inputs:\n      tick: dora/timer/millis/33\n"
        "    outputs:\n      - image\n"
        "  - id: sink\n    path: sink.py\n    inputs:\n      image: src/image\n"
        f"    env:\n      P7_OUT: {json.dumps(str(out))}\n      P7_SECONDS: '{seconds}'\n")
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    proc = subprocess.Popen([tool, "run", "flow.yml"], cwd=d, env=env,  # noqa: S603
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(1.5)
        c0, t0 = _cpu_seconds([proc.pid]), time.monotonic()
        time.sleep(seconds * 0.8)
        cpu = 100.0 * (_cpu_seconds([proc.pid]) - c0) / (time.monotonic() - t0)
        deadline = time.monotonic() + seconds + 30
        while not out.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    if not out.exists():
        return None
    time.sleep(0.1)
    return json.loads(out.read_text()), cpu


def main(argv: list[str] | None = None) -> int:
    args = parse_args(__doc__ or "", argv)
    isolate_ros()
    seconds, warm = (3.0, 10) if args.quick else (10.0, 30)
    plain = dict(os.environ)
    repo = str(Path(__file__).resolve().parents[1])  # children import bench._components
    os.environ["PYTHONPATH"] = os.pathsep.join(
        p for p in (repo, os.environ.get("PYTHONPATH", "")) if p)
    notes: list[str] = []
    res: dict[str, dict[str, Any]] = {}
    counts: dict[str, dict[str, int]] = {k: {} for k in (
        "ours", "ours_dds", "ours_default_transport", "ours_threads", "ours_threads_dds")}
    tmp = tempfile.mkdtemp(prefix="sugar-p7-")
    try:
        for key, fn in (
            ("dora", lambda: dora(seconds, tmp)),
            ("ours", lambda: ours(seconds, "processes", "auto", tmp, counts=counts["ours"])),
            ("raw_rclpy", lambda: raw(seconds, plain)),
            ("ours_dds", lambda: ours(seconds, "processes", "auto", tmp, shm=False,
                                      counts=counts["ours_dds"])),
            ("ours_default_transport", lambda: ours(seconds, "processes", "default", tmp,
                                                    shm=False,
                                                    counts=counts["ours_default_transport"])),
            ("ours_threads", lambda: ours(seconds, "threads", "auto", tmp, True,
                                          counts["ours_threads"])),
            ("ours_threads_dds", lambda: ours(seconds, "threads", "auto", tmp, False,
                                              counts["ours_threads_dds"])),
        ):
            got = fn()
            if got is None:
                notes.append(f"{key}: not measured (dora-rs not installed: pip install "
                             "-e '.[bench]')")
                continue
            res[key] = _summary(got[0], got[1], warm)
            if counts.get(key):
                res[key].update(counts[key])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    for key, r in res.items():
        how = "".join(f", {label} {r[k]}" for k, label in (
            ("in_process", "publishes in-process"), ("shared_memory", "through shared memory"),
            ("via_dds", "to DDS"), ("sink_overrun", "lost (slot rewritten)")) if k in r)
        notes.append(f"{key}: p50 {r['p50']:.2f} ms, p99 {r['p99']:.2f} ms, n={r['n']}, "
                     f"CPU {r['cpu_pct']:.1f} % of a core{how}")
    ok = all(r["n"] >= (seconds * 30 - warm) * 0.8 for r in res.values()) and "ours" in res
    if "ours" in res and not res["ours"].get("shared_memory"):
        ok = False
        notes.append("ours: no publish went through shared memory")
    base = res.get("dora")
    ratio = res["ours"]["p50"] / base["p50"] if base and "ours" in res else float("nan")
    res_o = res.get("ours", {"p50": float("nan"), "p99": float("nan"), "n": 0})
    result = BenchResult(
        id="P7", what="large messages: 640×480 RGB Image at 30 Hz, component → component",
        command="python -m bench.p7_large_messages" + (" --quick" if args.quick else ""),
        unit="ms", ours={"median": res_o["p50"], "p99": res_o["p99"], "n": res_o["n"]},
        baseline={"median": base["p50"], "p99": base["p99"], "n": base["n"]} if base else None,
        ratio=ratio, goal="p50 ≤ 2× dora-rs 1.1 (Python nodes)", met=bool(ratio <= 2.0),
        correct=ok, notes=notes, quick=args.quick,
        extra={"systems": res, "load": os.getloadavg()},
    )
    return emit(result, save=not args.no_save)


if __name__ == "__main__":
    raise SystemExit(main())
