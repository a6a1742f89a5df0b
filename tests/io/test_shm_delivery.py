"""Shared-memory delivery (sugarcoat.io.shm_delivery): real rclpy, real DDS, real processes.

A message that went through shared memory is counted by its publisher (``shared_memory``)
and by the subscription's registration (``delivered``); one that went through DDS is
counted by neither. Every message carries its index in its first bytes, so loss and
duplication are seen.
"""

from __future__ import annotations

import os
import socket
import struct
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from sugarcoat.io import intra_process, shm_delivery
from sugarcoat.io.shm_delivery import layout
from tests.io._helpers import Spinner, wait_for

pytestmark = [pytest.mark.ros]


# -- pure parts -------------------------------------------------------------------------
def test_large_fields_are_the_top_level_byte_arrays() -> None:
    from nav_msgs.msg import OccupancyGrid
    from sensor_msgs.msg import CompressedImage, Image, PointCloud2
    from std_msgs.msg import ByteMultiArray, String

    assert shm_delivery.large_fields(Image) == (("_data", "B"),)
    assert shm_delivery.large_fields(CompressedImage) == (("_data", "B"),)
    assert shm_delivery.large_fields(PointCloud2) == (("_data", "B"),)
    assert shm_delivery.large_fields(OccupancyGrid) == (("_data", "b"),)
    assert shm_delivery.large_fields(ByteMultiArray) == ()  # octet[]: a list of bytes
    assert shm_delivery.large_fields(String) == ()
    assert shm_delivery.large_fields(object) == ()  # not a message class


def test_directory_is_used_only_when_private_and_ours(monkeypatch: pytest.MonkeyPatch) -> None:
    import tempfile

    root = Path(tempfile.mkdtemp(prefix="shm-t-"))  # short: socket paths go under it
    try:
        good = root / "good"
        good.mkdir(mode=0o700)
        os.chmod(good, 0o700)
        opened = root / "open"
        opened.mkdir()
        os.chmod(opened, 0o755)
        a_file = root / "file"
        a_file.write_text("x")
        for value, expected in ((None, None), ("relative/dir", None), (str(opened), None),
                                (str(a_file), None), (str(root / "missing"), None),
                                ("/" + "d" * 80, None), (str(good), str(good))):
            if value is None:
                monkeypatch.delenv(shm_delivery.ENV, raising=False)
            else:
                monkeypatch.setenv(shm_delivery.ENV, value)
            assert shm_delivery.directory() == expected, value
    finally:
        shm_delivery.remove_directory(str(root))


def test_make_directory_removes_those_of_dead_launchers() -> None:
    dead = subprocess.Popen([sys.executable, "-c", "pass"])  # noqa: S603
    dead.wait()
    base = "/dev/shm" if os.access("/dev/shm", os.W_OK) else None
    if base is None:
        pytest.skip("no writable /dev/shm")
    stale = Path(base) / f"sugarcoat-{os.getuid()}-{dead.pid}-test"
    live = Path(base) / f"sugarcoat-{os.getuid()}-{os.getpid()}-test"
    for d in (stale, live):
        (d / "topic").mkdir(parents=True, exist_ok=True)
    try:
        made = shm_delivery.make_directory()
        assert not stale.exists() and live.exists()
        assert os.stat(made).st_mode & 0o777 == 0o700
        shm_delivery.remove_directory(made)
        assert not os.path.exists(made)
        shm_delivery.remove_directory(made)  # gone already: no error
    finally:
        shm_delivery.remove_directory(str(live))
        shm_delivery.remove_directory(str(stale))


# -- one process, two nodes ------------------------------------------------------------
@pytest.fixture
def shm_dir(monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    d = shm_delivery.make_directory()
    monkeypatch.setenv(shm_delivery.ENV, d)
    yield d
    shm_delivery.remove_directory(d)


@pytest.fixture
def spinner(ros_context: Any) -> Iterator[Spinner]:
    s = Spinner(ros_context)
    yield s
    s.close()


def _reliable(depth: int = 100) -> Any:
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)


def _image(i: int, size: int = 64 * 48 * 3, frame: str = "cam") -> Any:
    from sensor_msgs.msg import Image

    img = Image(height=48, width=64, encoding="rgb8", step=64 * 3)
    img.header.frame_id = frame
    img.header.stamp.sec, img.header.stamp.nanosec = 1000 + i, 7 * i
    img.data = struct.pack("<I", i) + bytes((i + k) % 251 for k in range(size - 4))
    return img


class Pair:
    """A publisher node and a registered subscriber node of one context."""

    def __init__(self, ctx: Any, spinner: Spinner, topic: str, msg_type: Any) -> None:
        import rclpy

        self.pub_node = rclpy.create_node("shm_pub", context=ctx)
        self.sub_node = rclpy.create_node("shm_sub", context=ctx)
        self.got: list[Any] = []
        self.threads: set[int] = set()
        self.lock = threading.Lock()
        self.ros_pub = self.pub_node.create_publisher(msg_type, topic, _reliable())
        self.pub = intra_process.local_publisher(self.pub_node, self.ros_pub)
        self.sub = intra_process.subscribe(self.sub_node, msg_type, topic, self._on, _reliable())
        self.local = shm_delivery.registered(self.sub)
        spinner.add(self.pub_node)
        spinner.add(self.sub_node)

    def _on(self, msg: Any) -> None:
        with self.lock:
            self.got.append(msg)
            self.threads.add(threading.get_ident())

    def received(self) -> int:
        with self.lock:
            return len(self.got)


def test_messages_go_through_shared_memory_whole(ros_context: Any, shm_dir: str,
                                                  spinner: Spinner) -> None:
    from sensor_msgs.msg import Image

    p = Pair(ros_context, spinner, "/shm_t/image", Image)
    assert isinstance(p.pub, shm_delivery.ShmPublisher) and p.local is not None
    assert wait_for(lambda: p.pub.targets() != (), timeout=10.0)
    sent = [_image(i) for i in range(20)]
    sent[10] = _image(10, frame="other")  # a changed header: the head is made again
    sent[15] = _image(15, size=32 * 24 * 3)  # a smaller message
    sent[15].height, sent[15].width, sent[15].step = 24, 32, 32 * 3
    for img in sent:
        assert p.pub.publish(img) is True
    assert wait_for(lambda: p.received() == len(sent), timeout=10.0), (
        p.received(), p.local.delivered, p.local.overrun, p.local.refused, p.local.pending())
    for a, b in zip(p.got, sent, strict=True):
        assert a == b  # every field, the stamp and the bytes
        assert a is not b and a.data is not b.data
    assert (p.pub.shared_memory, p.pub.via_dds) == (20, 0)
    assert (p.local.delivered, p.local.overrun, p.local.refused) == (20, 0, 0)
    assert threading.get_ident() not in p.threads  # delivered in the executor's thread


def test_a_field_changed_in_place_is_sent_changed(ros_context: Any, shm_dir: str,
                                                   spinner: Spinner) -> None:
    from sensor_msgs.msg import PointCloud2, PointField

    p = Pair(ros_context, spinner, "/shm_t/cloud", PointCloud2)
    assert wait_for(lambda: p.pub.targets() != (), timeout=10.0)
    cloud = PointCloud2(height=1, width=4, point_step=4, row_step=16)
    cloud.fields = [PointField(name="x", offset=0, datatype=7, count=1)]
    cloud.data = bytes(range(16))
    p.pub.publish(cloud)
    cloud.fields[0].name = "y"  # the same list, changed in place
    cloud.data = bytes(range(16, 32))
    p.pub.publish(cloud)
    assert wait_for(lambda: p.received() == 2, timeout=10.0)
    assert [m.fields[0].name for m in p.got] == ["x", "y"]
    assert bytes(p.got[1].data) == bytes(range(16, 32)) and p.pub.shared_memory == 2


def test_an_int8_array_keeps_its_type(ros_context: Any, shm_dir: str, spinner: Spinner) -> None:
    from nav_msgs.msg import OccupancyGrid

    p = Pair(ros_context, spinner, "/shm_t/map", OccupancyGrid)
    assert wait_for(lambda: p.pub.targets() != (), timeout=10.0)
    grid = OccupancyGrid()
    grid.info.width, grid.info.height = 4, 2
    grid.data = [-1, 0, 100, 50, -1, -1, 0, 1]
    p.pub.publish(grid)
    assert wait_for(lambda: p.received() == 1, timeout=10.0)
    (got,) = p.got
    assert got.data.typecode == "b" and list(got.data) == [-1, 0, 100, 50, -1, -1, 0, 1]
    assert got == grid and p.pub.shared_memory == 1


def test_an_outside_subscriber_turns_it_to_dds_and_nothing_is_lost_or_doubled(
        ros_context: Any, shm_dir: str, spinner: Spinner) -> None:
    import rclpy
    from sensor_msgs.msg import Image

    p = Pair(ros_context, spinner, "/shm_t/switch", Image)
    assert wait_for(lambda: p.pub.targets() != (), timeout=10.0)
    outside_node = rclpy.create_node("shm_outside", context=ros_context)
    outside: list[int] = []
    n = 0

    def send(k: int) -> None:
        nonlocal n
        for _ in range(k):
            p.pub.publish(_image(n))
            n += 1

    send(5)  # shared memory
    osub = outside_node.create_subscription(  # not registered: somebody outside
        Image, "/shm_t/switch", lambda m: outside.append(struct.unpack_from("<I", m.data)[0]),
        _reliable())
    spinner.add(outside_node)
    assert wait_for(lambda: p.ros_pub.get_subscription_count() == 2, timeout=10.0)
    first_dds = n
    send(5)  # DDS: both get them
    assert wait_for(lambda: len(outside) == 5, timeout=10.0), outside
    outside_node.destroy_subscription(osub)
    assert wait_for(lambda: p.ros_pub.get_subscription_count() == 1, timeout=10.0)
    assert wait_for(lambda: p.pub.targets() != (), timeout=10.0)
    send(5)  # shared memory again
    assert wait_for(lambda: p.received() == 15, timeout=10.0), p.received()
    idx = [struct.unpack_from("<I", m.data)[0] for m in p.got]
    assert sorted(idx) == list(range(15))  # each once
    assert sorted(outside) == list(range(first_dds, first_dds + 5))
    assert (p.pub.shared_memory, p.pub.via_dds) == (10, 5)
    assert p.local.delivered == 10


def test_bad_notices_are_refused_and_the_receiver_goes_on(ros_context: Any, shm_dir: str,
                                                         spinner: Spinner) -> None:
    from sensor_msgs.msg import Image

    p = Pair(ros_context, spinner, "/shm_t/hostile", Image)
    assert wait_for(lambda: p.pub.targets() != (), timeout=10.0)
    p.pub.publish(_image(0))
    assert wait_for(lambda: p.received() == 1, timeout=10.0)
    seg = p.pub._seg[0]  # the real segment: the forged notices point into it
    arr = layout.ARRAY_LEN.pack

    def notice(slot: int = 0, seq: int = 2, head: int = 0, total: int = 9216, name: str = seg,
               magic: bytes = layout.MAGIC, lengths: tuple[int, ...] = (9216,)) -> bytes:
        return layout.NOTICE.pack(magic, layout.VERSION, len(lengths), 0, slot, seq, head,
                                  total, 0, 0, name.encode()) + b"".join(map(arr, lengths))

    forged = [b"", b"x" * 10, b"\0" * 600, notice(magic=b"EVIL"), notice(slot=layout.SLOTS),
              notice(name="../../../etc/passwd"), notice(name="p-1-1-1.shm"),
              notice(total=10, lengths=(9216,)), notice(total=1 << 40, lengths=(1 << 40,)),
              notice(lengths=(1, 2))]
    refused = p.local.refused
    for f in forged:
        assert p.local.take(f) is None
    assert p.local.refused == refused + len(forged)
    assert p.local.take(notice(seq=12345, head=100, total=100 + 9216)) is None  # wrong seq
    # sent to the subscriber's socket: dropped, and the next real message still arrives
    with socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM) as s:
        for f in forged:
            if f:
                s.sendto(f, p.local.path)
    p.pub.publish(_image(1))
    assert wait_for(lambda: p.received() == 2, timeout=10.0)
    assert p.got[1] == _image(1)


def test_a_slot_rewritten_before_it_is_taken_is_lost_not_garbled(
        ros_context: Any, shm_dir: str) -> None:
    """A subscriber that is not read (no receiver thread: its socket is read by hand here)
    while the publisher writes more than SLOTS messages loses the old ones."""
    import rclpy
    from sensor_msgs.msg import Image

    pub_node = rclpy.create_node("shm_slow_pub", context=ros_context)
    sub_node = rclpy.create_node("shm_slow_sub", context=ros_context)
    ros_pub = pub_node.create_publisher(Image, "/shm_t/slow", _reliable())
    pub = intra_process.local_publisher(pub_node, ros_pub)
    rsub = sub_node.create_subscription(Image, "/shm_t/slow", lambda _m: None, _reliable())
    local = shm_delivery.ShmSubscription(sub_node, lambda _m: None, shm_dir)
    assert local.attach(rsub) and local.open()
    try:
        assert wait_for(lambda: pub.targets() == (local.path,), timeout=10.0)
        for i in range(layout.SLOTS + 1):
            assert pub.publish(_image(i))
        notices = [local.sock.recv(512) for _ in range(layout.SLOTS + 1)]
        assert local.take(notices[0]) is None and local.overrun == 1  # slot 0 rewritten
        assert local.take(notices[-1]) == _image(layout.SLOTS)
        assert local.take(notices[1]) == _image(1)
    finally:
        local.close()


def test_a_destroyed_publisher_removes_its_segment(ros_context: Any, shm_dir: str,
                                                   spinner: Spinner) -> None:
    from sensor_msgs.msg import Image

    p = Pair(ros_context, spinner, "/shm_t/gone", Image)
    assert wait_for(lambda: p.pub.targets() != (), timeout=10.0)
    p.pub.publish(_image(0))
    seg = Path(p.pub.dir) / p.pub._seg[0]
    assert seg.exists()
    intra_process.unadvertise(p.pub_node, p.ros_pub)
    assert not seg.exists()
    sock = Path(p.local.path)
    intra_process.unsubscribe(p.sub_node, p.sub)
    assert not sock.exists() and not sock.with_suffix(".who").exists()


def test_off_without_the_directory(ros_context: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    import rclpy
    from sensor_msgs.msg import Image

    monkeypatch.delenv(shm_delivery.ENV, raising=False)
    node = rclpy.create_node("shm_off", context=ros_context)
    pub = node.create_publisher(Image, "/shm_t/off", 10)
    sub = intra_process.subscribe(node, Image, "/shm_t/off", lambda _m: None, 10)
    assert intra_process.local_publisher(node, pub) is None
    assert shm_delivery.registered(sub) is None


# -- two processes ----------------------------------------------------------------------
CHILD = textwrap.dedent("""
    import struct, sys, time, rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Image
    from sugarcoat.io import intra_process, shm_delivery
    rclpy.init()
    node = rclpy.create_node("shm_child")
    got = []
    sub = intra_process.subscribe(node, Image, "/shm_x/image",
                                  lambda m: got.append(struct.unpack_from("<I", m.data)[0]),
                                  QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    assert shm_delivery.registered(sub) is not None
    from rclpy.experimental import EventsExecutor
    ex = EventsExecutor()
    ex.add_node(node)
    deadline = time.monotonic() + 60
    reported = 0
    while time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.02)
        if len(got) != reported:
            reported = len(got)
            print(" ".join(map(str, got)), flush=True)
""")


def test_a_subscriber_process_killed_is_forgotten(ros_context: Any, shm_dir: str) -> None:
    import rclpy
    from sensor_msgs.msg import Image

    node = rclpy.create_node("shm_parent", context=ros_context)
    ros_pub = node.create_publisher(Image, "/shm_x/image", _reliable())
    pub = intra_process.local_publisher(node, ros_pub)
    child = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE,  # noqa: S603
                             text=True)
    lines: list[str] = []

    def read() -> None:
        for line in child.stdout:
            lines.append(line)

    threading.Thread(target=read, daemon=True).start()
    try:
        assert wait_for(lambda: pub.targets() != (), timeout=30.0)
        for i in range(10):
            assert pub.publish(_image(i))
        assert wait_for(lambda: bool(lines) and lines[-1].split() == [str(i) for i in
                                                                      range(10)], timeout=20.0)
        (path,) = pub.targets()
        child.kill()
        child.wait(timeout=10)
        deadline = time.monotonic() + 10.0
        while os.path.exists(path) and time.monotonic() < deadline:
            pub.publish(_image(99))  # the notice is refused: the socket file is removed
            time.sleep(0.05)
        assert not os.path.exists(path)
        assert pub.targets() == ()  # nobody registered: DDS (also for the ghost reader)
        assert pub.publish(_image(100)) is False
    finally:
        if child.poll() is None:
            child.kill()
            child.wait(timeout=10)
