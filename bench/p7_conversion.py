"""Would a hand-written CDR codec make P7 faster? ``python -m bench.p7_conversion``.

P7's remaining gap to dora-rs was put down to rclpy's conversion of the 921 KB ``data``
field of a 640×480 RGB ``sensor_msgs/Image``. A codec on our side can only reach DDS
through rclpy's raw paths: ``Publisher.publish(bytes)`` (``publish_raw``) and
``create_subscription(..., raw=True)`` (the callback gets ``bytes``). This script measures
what those paths cost against the message paths, with the cheapest codec possible (encode:
the serialized prefix joined with ``data``; decode: one ``array.frombytes`` of the payload
tail into a fresh ``Image``), so any real codec can only do worse than the ``bytes``/``raw``
rows:

- ``inproc``: timeit in one process (default allocator, and the heap kept as below):
  ``serialize_message``, ``deserialize_message``, assigning ``data`` from bytes /
  bytearray / ``array('B')`` (and whether the array is kept without a copy, with rosidl's
  field checks off — the default — and on), the minimal encode and decode;
- ``cross``: a publisher process and a subscriber process on the Launcher's transport
  profile (shared memory, 16 MB segments, LOCALHOST): CPU per message of each (whole
  process, ``process_time``) and the subscriber's minor page faults per message, for
  ``publish(msg)`` vs ``publish(bytes)`` × normal vs ``raw=True`` + decode, in interleaved
  rounds; also with glibc's allocator told to keep freed blocks in the heap
  (``MALLOC_MMAP_THRESHOLD_`` / ``MALLOC_TRIM_THRESHOLD_``).

Both tables run in child processes (the allocator's state decides the figures).

``--quick`` shortens every run. Prints a table; nothing is saved (not a goal of the table).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import timeit
from typing import Any

__all__ = ["cross", "inproc", "main"]

_N = 640 * 480 * 3
#: glibc's allocator with a fixed mmap threshold and trim threshold: freed 921 KB blocks stay
#: in the heap (no fresh pages, no page faults, on the next allocation)
_KEEP_HEAP = {"MALLOC_MMAP_THRESHOLD_": str(16 * 1024 * 1024),
              "MALLOC_TRIM_THRESHOLD_": str(32 * 1024 * 1024)}


def _ms(fn: Any, number: int) -> str:
    """Best of five: ms per call, and the minor page faults per call (fresh pages of a new
    921 KB allocation are what makes these figures swing with the allocator's state)."""
    import resource

    f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    best = min(timeit.repeat(fn, number=number, repeat=5)) / number * 1e3
    faults = (resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0) / (5 * number)
    return f"{best:.3f} ms ({faults:.0f} faults/call)"


def inproc(number: int = 200) -> dict[str, Any]:
    """In-process costs (ms) of the conversions and of the minimal codec."""
    import array

    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import Image

    img = Image(height=480, width=640, encoding="rgb8", step=640 * 3)
    img.header.frame_id = "camera"
    img.data = bytes(_N)
    wire = serialize_message(img)
    prefix = wire[:-_N]
    raw, arr = bytes(_N), array.array("B", bytes(_N))

    def encode() -> bytes:
        return b"".join([prefix, img.data])

    def decode() -> Any:
        out = array.array("B")
        out.frombytes(memoryview(wire)[len(wire) - _N:])
        msg = Image()
        msg._data = out  # noqa: SLF001 - the cheapest store there is
        return msg

    img.data = arr
    kept_default = img.data is arr
    checked = Image(check_fields=True)
    checked.data = arr
    return {
        "encapsulation": wire[:4].hex(" "),
        "serialized_bytes": len(wire),
        "serialize_message": _ms(lambda: serialize_message(img), number),
        "deserialize_message": _ms(lambda: deserialize_message(wire, Image), number),
        "assign data=bytes": _ms(lambda: setattr(img, "data", raw), number),
        "assign data=bytearray": _ms(lambda: setattr(img, "data", bytearray(raw)), number),
        "assign data=array('B')": _ms(lambda: setattr(img, "data", arr), number),
        "array kept without copy (checks off)": kept_default,
        "array kept without copy (check_fields=True)": checked.data is arr,
        "minimal encode (join)": _ms(encode, number),
        "minimal decode (frombytes)": _ms(decode, number),
    }


_PUB = r"""
import json, resource, sys, time, rclpy
from sensor_msgs.msg import Image
from rclpy.serialization import serialize_message
rclpy.init()
node = rclpy.create_node("p7c_source")
pub = node.create_publisher(Image, "p7c/image", 10)
N, count, mode = 640 * 480 * 3, int(sys.argv[2]), sys.argv[1]
img = Image(height=480, width=640, encoding="rgb8", step=640 * 3)
img.data = bytes(N)
prefix = serialize_message(img)[:-N]
end = time.monotonic() + 20
while pub.get_subscription_count() < 1 and time.monotonic() < end:
    time.sleep(0.05)
time.sleep(1.0)
c0 = time.process_time()
for _ in range(count):
    pub.publish(b"".join([prefix, img.data]) if mode == "bytes" else img)
    time.sleep(0.01)
print(json.dumps((time.process_time() - c0) / count * 1e3), flush=True)
time.sleep(1.0)
"""

_SUB = r"""
import array, json, resource, sys, time, rclpy
from sensor_msgs.msg import Image
rclpy.init()
node = rclpy.create_node("p7c_sink")
N, count, raw = 640 * 480 * 3, int(sys.argv[2]), sys.argv[1] == "raw"
seen = {"n": 0, "c0": 0.0, "f0": 0}
def got(m):
    if raw:
        data = array.array("B")
        data.frombytes(memoryview(m)[len(m) - N:])
        msg = Image()
        msg._data = data
    if seen["n"] == 0:
        seen["c0"] = time.process_time()
        seen["f0"] = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    seen["n"] += 1
node.create_subscription(Image, "p7c/image", got, 10, raw=raw)
end = time.monotonic() + 40
while time.monotonic() < end and seen["n"] < count:
    rclpy.spin_once(node, timeout_sec=0.05)
n = max(1, seen["n"] - 1)
faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - seen["f0"]
print(json.dumps([(time.process_time() - seen["c0"]) / n * 1e3, faults / n, seen["n"]]))
"""


def cross(rounds: int = 3, count: int = 300) -> dict[str, list[tuple[float, float, float]]]:
    """CPU (ms per message: publisher, subscriber) and subscriber page faults per message,
    per ``publisher→subscriber`` path, one entry per round."""
    from sugarcoat.launch.transport import LARGE_SEGMENT, profile_xml

    out: dict[str, list[tuple[float, float, float]]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        prof = os.path.join(tmp, "profile.xml")
        with open(prof, "w", encoding="utf-8") as fh:
            fh.write(profile_xml(True, shm=True, segment=LARGE_SEGMENT))
        base = dict(os.environ, FASTRTPS_DEFAULT_PROFILES_FILE=prof,
                    ROS_AUTOMATIC_DISCOVERY_RANGE="SYSTEM_DEFAULT")
        for _ in range(rounds):
            for pub_mode, sub_mode, heap in (("msg", "msg", ""), ("bytes", "msg", ""),
                                             ("msg", "raw", ""), ("bytes", "raw", ""),
                                             ("msg", "msg", " heap kept"),
                                             ("bytes", "raw", " heap kept")):
                env = dict(base, **(_KEEP_HEAP if heap else {}))
                sub = subprocess.Popen(  # noqa: S603
                    [sys.executable, "-c", _SUB, sub_mode, str(count)], env=env,
                    stdout=subprocess.PIPE, text=True)
                pub = subprocess.Popen(  # noqa: S603
                    [sys.executable, "-c", _PUB, pub_mode, str(count)], env=env,
                    stdout=subprocess.PIPE, text=True)
                try:
                    sub_out, _ = sub.communicate(timeout=count / 20 + 60)
                    pub_out, _ = pub.communicate(timeout=30)
                finally:
                    for proc in (pub, sub):
                        if proc.poll() is None:
                            proc.kill()
                            proc.wait(timeout=5)
                sub_cpu, faults, got = json.loads(sub_out.strip().splitlines()[-1])
                pub_cpu = json.loads(pub_out.strip().splitlines()[-1])
                if got < count * 0.9:
                    print(f"  {pub_mode}->{sub_mode}: only {got} of {count} received")
                out.setdefault(f"{pub_mode}->{sub_mode}{heap}", []).append(
                    (pub_cpu, sub_cpu, faults))
    return out


def main(argv: list[str] | None = None) -> int:
    """Print both tables."""
    from bench.common import isolate_ros

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--inproc", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.inproc:  # the child of the in-process table
        print(json.dumps(inproc(args.inproc)))
        return 0
    isolate_ros()
    print(f"load average {os.getloadavg()[0]:.2f}")
    tables = {}
    for label, extra in (("default allocator", {}), ("glibc: heap kept", _KEEP_HEAP)):
        child = subprocess.run(  # noqa: S603
            [sys.executable, "-m", "bench.p7_conversion", "--inproc",
             str(50 if args.quick else 200)], env=dict(os.environ, **extra),
            capture_output=True, text=True, timeout=300, check=True)
        tables[label] = json.loads(child.stdout.strip().splitlines()[-1])
    print(f"{'in process':45s} " + " | ".join(tables))
    for key in tables["default allocator"]:
        print(f"{key:45s} " + " | ".join(str(t[key]) for t in tables.values()))
    res = cross(1 if args.quick else 3, 90 if args.quick else 300)
    print("path (publisher->subscriber)   pub CPU ms/msg   sub CPU ms/msg   sub faults/msg")
    for path, rows in res.items():
        med = [statistics.median(r[i] for r in rows) for i in range(3)]
        print(f"{path:30s} {med[0]:14.3f} {med[1]:16.3f} {med[2]:16.0f}   "
              f"(rounds: {', '.join(f'{r[0]:.2f}/{r[1]:.2f}' for r in rows)})")
    print(f"load average {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
