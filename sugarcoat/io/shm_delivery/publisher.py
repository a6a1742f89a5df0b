"""The publishing side of shared-memory delivery: :class:`ShmPublisher`."""

from __future__ import annotations

import contextlib
import copy
import errno
import fcntl
import json
import mmap
import os
import socket
import struct
import termios
import threading
import time
from array import array
from collections import Counter
from typing import Any

from sugarcoat.io.intra_process import _publisher_eligible
from sugarcoat.io.shm_delivery.layout import (
    ARRAY_LEN,
    MAGIC,
    MAX_MESSAGE,
    NOTICE,
    OWNED,
    RECHECK_S,
    SEQ,
    SLOT_HEADER,
    SLOTS,
    STAMP,
    SWITCHED,
    VERSION,
    alive,
    large_fields,
    next_id,
    remove_registration,
    topic_directory,
    who_path,
)

__all__ = ["BACKPRESSURE_S", "ShmPublisher"]

#: the longest a publish waits for a subscriber that is behind by all but one slot
BACKPRESSURE_S = 0.1


def _truesize(size: int) -> int:
    """What one unread datagram of ``size`` bytes weighs in the sender's queue (measured
    once on a socket pair: the kernel counts buffers, not bytes)."""
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)
    try:
        a.send(b"\0" * size)
        return max(1, struct.unpack("i", fcntl.ioctl(a.fileno(), termios.TIOCOUTQ,
                                                     b"\0\0\0\0"))[0])
    except OSError:
        return 0
    finally:
        a.close()
        b.close()


class ShmPublisher:
    """Publishes through an rclpy publisher, through shared memory when only registered
    subscriptions of the Launcher's processes listen.

    Args:
        node: the publisher's node (its graph view is read).
        publisher: the rclpy publisher.
        root: the Launcher's directory (:func:`directory`).
    """

    def __init__(self, node: Any, publisher: Any, root: str) -> None:
        self.node = node
        self.publisher = publisher
        self.topic = publisher.topic_name
        self.msg_type = publisher.msg_type
        self.fields = large_fields(self.msg_type)
        #: False: always DDS (a type without byte arrays, transient_local, lifespan...)
        self.eligible = bool(self.fields) and _publisher_eligible(publisher.qos_profile)
        self.dir = topic_directory(root, self.topic, self.msg_type)
        #: the header is kept apart: its stamp travels in the notice, so the head of a
        #: stream of messages that differ in stamp and arrays only is serialized once
        self._header = self.msg_type.get_fields_and_field_types().get("header") \
            == "std_msgs/Header" if self.fields else False
        skip = {slot for slot, _ in self.fields} | {"_check_fields"}
        if self._header:
            skip.add("_header")  # its frame id is in the key, its stamp in the notice
        self._rest = tuple(s for s in getattr(self.msg_type, "__slots__", ()) if s not in skip)
        self._head_key: Any = None
        self._head_bytes = b""
        self._switched = True
        self._id = next_id()
        self._socks: dict[str, socket.socket] = {}  # a connected socket per subscriber
        self._lagging: set[str] = set()  # behind after a full wait: not waited for again
        self._truesize = 0  # what one unread notice weighs in a socket's send queue
        self._key: tuple[int, int] | None = None
        self._at = 0.0
        self._targets: tuple[str, ...] = ()
        self._seg: tuple[str, mmap.mmap, int] | None = None  # name, map, slot capacity
        self._gen = 0
        self._n = 0
        self._lock = threading.Lock()
        self._empty = {tc: array(tc) for _, tc in self.fields}
        #: publishes sent through shared memory / to DDS; notices a full socket refused
        self.shared_memory = 0
        self.via_dds = 0
        self.refused = 0

    # -- who listens ---------------------------------------------------------------
    def _scan(self) -> list[tuple[str, tuple[str, str]]]:
        """The live registered subscriptions: (socket path, (namespace, node name)); the
        files of dead processes are removed."""
        out = []
        try:
            names = os.listdir(self.dir)
        except OSError:
            return out
        for name in names:
            m = OWNED.match(name)
            if m is None:
                continue
            if not alive(int(m.group(1))):
                with contextlib.suppress(OSError):
                    os.unlink(os.path.join(self.dir, name))
                continue
            if not name.endswith(".sock"):
                continue
            path = os.path.join(self.dir, name)
            try:
                with open(who_path(path), encoding="utf-8") as fh:
                    who = json.loads(fh.read(4096))
                out.append((path, (str(who["namespace"]), str(who["name"]))))
            except (OSError, ValueError, KeyError, TypeError):
                continue
        return out

    def targets(self) -> tuple[str, ...]:
        """The subscriber sockets to send to, or ``()``: DDS."""
        count = self.publisher.get_subscription_count()
        if count == 0:
            return ()
        try:
            mtime = os.stat(self.dir).st_mtime_ns
        except OSError:
            return ()
        key, now = (count, mtime), time.monotonic()
        if key == self._key and now - self._at < RECHECK_S:
            return self._targets
        self._key, self._at, self._targets = key, now, ()
        subs = self._scan()
        if len(subs) != count:
            return ()
        try:
            graph = Counter((i.node_namespace, i.node_name)
                            for i in self.node.get_subscriptions_info_by_topic(self.topic))
        except Exception:  # noqa: BLE001 - a node being destroyed
            return ()
        if graph != Counter(who for _, who in subs):
            return ()
        self._targets = tuple(path for path, _ in subs)
        return self._targets

    # -- the segment ---------------------------------------------------------------
    def _segment(self, total: int) -> tuple[str, mmap.mmap, int]:
        seg = self._seg
        if seg is not None and seg[2] >= total:
            return seg
        cap = max(64 * 1024, (total + total // 4 + 4095) // 4096 * 4096)
        self._gen += 1
        name = f"p-{os.getpid()}-{self._id}-{self._gen}.shm"
        path = os.path.join(self.dir, name)
        size = SLOTS * (SLOT_HEADER + cap)
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o600)
        try:
            os.ftruncate(fd, size)
            mm = mmap.mmap(fd, size)
        finally:
            os.close(fd)
        self._drop_segment()
        self._seg = (name, mm, cap)
        return self._seg

    def _drop_segment(self) -> None:
        if self._seg is not None:
            name, mm, _ = self._seg
            self._seg = None
            with contextlib.suppress(OSError):
                os.unlink(os.path.join(self.dir, name))
            with contextlib.suppress(BufferError):
                mm.close()

    def _head(self, msg: Any) -> bytes:
        """The CDR of ``msg`` without its byte arrays (and with a zero header stamp): a
        shallow copy is serialized, the caller's message is not touched. The last one is
        kept while the other fields compare equal (a snapshot of them: a field changed in
        place is seen)."""
        key = tuple(getattr(msg, s) for s in self._rest)
        if self._header:
            key += (msg.header.frame_id,)
        if key == self._head_key:
            return self._head_bytes
        from rclpy.serialization import serialize_message

        cls = type(msg)
        bare = cls.__new__(cls)
        for slot in cls.__slots__:
            setattr(bare, slot, getattr(msg, slot))
        for slot, tc in self.fields:
            setattr(bare, slot, self._empty[tc])
        if self._header:
            bare.header = type(msg.header)(frame_id=msg.header.frame_id)
        self._head_bytes = serialize_message(bare)
        self._head_key = copy.deepcopy(key)
        return self._head_bytes

    def _socket(self, path: str) -> socket.socket | None:
        sock = self._socks.get(path)
        if sock is None:
            sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
            sock.setblocking(False)
            try:
                sock.connect(path)
            except OSError:
                sock.close()
                self._gone(path)
                return None
            self._socks[path] = sock
        return sock

    def _gone(self, path: str) -> None:
        """A subscriber gone without goodbye: its files and our socket to it."""
        remove_registration(path)
        sock = self._socks.pop(path, None)
        if sock is not None:
            sock.close()
        self._lagging.discard(path)
        self._key = None

    def _unread(self, sock: socket.socket) -> int:
        """Notices sent on ``sock`` its subscriber has not taken yet."""
        try:
            queued = struct.unpack("i", fcntl.ioctl(sock.fileno(), termios.TIOCOUTQ,
                                                    b"\0\0\0\0"))[0]
        except OSError:
            return 0
        return queued // self._truesize if self._truesize else 0

    def _wait_room(self, socks: list[tuple[str, socket.socket | None]]) -> None:
        """Before a slot is written again: wait (up to :data:`BACKPRESSURE_S`) until each
        subscriber took all but the notices of the other slots, so a burst is not lost
        to a subscriber that is only a little behind. One still behind after a full wait
        is not waited for again until it caught up (a stopped process does not hold the
        publisher back)."""
        deadline = 0.0
        for path, sock in socks:
            if sock is None:
                continue
            if path in self._lagging:
                if self._unread(sock) < SLOTS // 2:
                    self._lagging.discard(path)  # caught up: waited for again next time
                continue
            while self._unread(sock) >= SLOTS - 1:
                now = time.monotonic()
                deadline = deadline or now + BACKPRESSURE_S
                if now >= deadline:
                    self._lagging.add(path)
                    break
                time.sleep(0.0002)

    def _send(self, msg: Any, targets: tuple[str, ...]) -> bool:
        head = self._head(msg)
        arrays = [memoryview(getattr(msg, slot)).cast("B") for slot, _ in self.fields]
        total = len(head) + sum(a.nbytes for a in arrays)
        if total > MAX_MESSAGE:
            return False
        name, mm, cap = self._segment(total)
        socks = [(path, self._socket(path)) for path in targets]
        self._wait_room(socks)
        slot = self._n % SLOTS
        seq = 2 * self._n + 2
        self._n += 1
        base = slot * (SLOT_HEADER + cap)
        SEQ.pack_into(mm, base, seq - 1)  # odd: being written
        pos = base + SLOT_HEADER
        mm[pos:pos + len(head)] = head
        pos += len(head)
        lengths = b""
        for a in arrays:
            mm[pos:pos + a.nbytes] = a
            pos += a.nbytes
            lengths += ARRAY_LEN.pack(a.nbytes)
        SEQ.pack_into(mm, base, seq)
        flags, sec, nsec = SWITCHED if self._switched else 0, 0, 0
        if self._header:
            flags |= STAMP
            sec, nsec = msg.header.stamp.sec, msg.header.stamp.nanosec
        notice = NOTICE.pack(MAGIC, VERSION, len(arrays), flags, slot, seq, len(head),
                              total, sec, nsec, name.encode()) + lengths
        self._switched = False
        if not self._truesize:
            self._truesize = _truesize(len(notice))
        for path, sock in socks:
            if sock is None:
                continue
            try:
                sock.send(notice)
            except (BlockingIOError, InterruptedError):
                self.refused += 1  # the subscriber's buffer is full: it lost this one
            except OSError as exc:
                if exc.errno in (errno.ECONNREFUSED, errno.ENOENT, errno.ENOTCONN):
                    self._gone(path)
                else:
                    self.refused += 1
        return True

    def publish(self, msg: Any, owned: bool = False) -> bool:
        """Publish ``msg``; True when it went through shared memory (``owned`` is accepted
        for :class:`~sugarcoat.io.intra_process.LocalPublisher`'s interface: the message
        is copied into the segment either way)."""
        if self.eligible:
            with self._lock:
                targets = self.targets()
                if targets and self._send(msg, targets):
                    self.shared_memory += 1
                    return True
        self.publisher.publish(msg)
        self.via_dds += 1
        self._switched = True
        return False

    def close(self) -> None:
        """Remove the segment and close the socket."""
        with self._lock:
            self._drop_segment()
            for sock in self._socks.values():
                sock.close()
            self._socks.clear()
