"""The subscribing side of shared-memory delivery: :class:`ShmSubscription`."""

from __future__ import annotations

import contextlib
import json
import mmap
import os
import socket
from array import array
from collections import OrderedDict
from typing import Any

from sugarcoat.io.intra_process import LocalSubscription
from sugarcoat.io.shm_delivery.layout import (
    ARRAY_LEN,
    MAGIC,
    MAPPED,
    MAX_MESSAGE,
    NOTICE,
    SEGMENT,
    SEQ,
    SLOT_HEADER,
    SLOTS,
    STAMP,
    SUN_PATH,
    SWITCHED,
    VERSION,
    alive,
    large_fields,
    next_id,
    remove_registration,
    topic_directory,
    who_path,
)

__all__ = ["ShmSubscription"]


class ShmSubscription(LocalSubscription):
    """A subscription registered for shared-memory delivery: its socket and its maps.

    Args:
        node: the subscriber's node.
        callback: the subscription's callback.
        root: the Launcher's directory.
    """

    def __init__(self, node: Any, callback: Any, root: str) -> None:
        super().__init__(node, callback)
        self.root = root
        self.dir = ""
        self.fields: tuple[tuple[str, str], ...] = ()
        self.sock: socket.socket | None = None
        self.path = ""
        self._maps: OrderedDict[str, tuple[mmap.mmap, memoryview]] = OrderedDict()
        self._dds_first = False
        self._shape: tuple[bytes, tuple[int, ...]] | None = None  # of the last message
        self._spare: tuple[tuple[bytes, tuple[int, ...]], Any] | None = None
        #: notices refused (malformed) / messages lost (their slot was rewritten)
        self.refused = 0
        self.overrun = 0

    def open(self) -> bool:
        """Bind the socket and name the node (False: not possible, stays on DDS)."""
        self.fields = large_fields(self.key[1])
        if not self.fields:
            return False
        from rclpy.qos import DurabilityPolicy

        if self.qos.durability != DurabilityPolicy.VOLATILE:
            return False
        self.dir = topic_directory(self.root, self.key[0], self.key[1])
        stem = os.path.join(self.dir, f"s-{os.getpid()}-{next_id()}")
        if len(stem) + 5 > SUN_PATH:
            return False
        try:
            os.makedirs(self.dir, mode=0o700, exist_ok=True)
            with open(who_path(stem + ".sock"), "w", encoding="utf-8") as fh:
                json.dump({"namespace": self.node.get_namespace(),
                           "name": self.node.get_name()}, fh)
            sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
            sock.setblocking(False)
            sock.bind(stem + ".sock")
        except OSError:
            with contextlib.suppress(OSError):
                os.unlink(who_path(stem + ".sock"))
            return False
        self.sock, self.path = sock, stem + ".sock"
        return True

    def close(self) -> None:
        """Unregister: the socket file first (no publisher counts it any more)."""
        remove_registration(self.path)
        if self.sock is not None:
            self.sock.close()
            self.sock = None
        for mm, mv in self._maps.values():
            mv.release()
            with contextlib.suppress(BufferError):
                mm.close()
        self._maps.clear()

    def _map(self, name: str) -> memoryview | None:
        got = self._maps.get(name)
        if got is not None:
            self._maps.move_to_end(name)
            return got[1]
        if SEGMENT.match(name) is None:
            return None
        try:
            fd = os.open(os.path.join(self.dir, name), os.O_RDONLY | os.O_NOFOLLOW)
        except OSError:
            return None
        try:
            size = os.fstat(fd).st_size
            if size <= 0 or size > SLOTS * (SLOT_HEADER + MAX_MESSAGE * 2):
                return None
            mm = mmap.mmap(fd, size, prot=mmap.PROT_READ)
        except (OSError, ValueError):
            return None
        finally:
            os.close(fd)
        prefix = name.rsplit("-", 1)[0] + "-"
        for old in [n for n in self._maps  # an older generation, a dead publisher's
                    if n.startswith(prefix) or not alive(int(n.split("-")[1]))]:
            omm, omv = self._maps.pop(old)
            omv.release()
            with contextlib.suppress(BufferError):
                omm.close()
        while len(self._maps) >= MAPPED:
            _, (omm, omv) = self._maps.popitem(last=False)
            omv.release()
            omm.close()
        mv = memoryview(mm)
        self._maps[name] = (mm, mv)
        return mv

    def take(self, notice: bytes) -> Any:
        """The message a notice points at, or None (refused or overrun: counted)."""
        from rclpy.serialization import deserialize_message

        n = len(self.fields)
        if len(notice) != NOTICE.size + n * ARRAY_LEN.size:
            self.refused += 1
            return None
        (magic, version, arrays, flags, slot, seq, head, total, sec, nsec,
         seg) = NOTICE.unpack_from(notice)
        lengths = [ARRAY_LEN.unpack_from(notice, NOTICE.size + i * ARRAY_LEN.size)[0]
                   for i in range(n)]
        mv = None
        if (magic == MAGIC and version == VERSION and arrays == n and slot < SLOTS
                and head + sum(lengths) == total <= MAX_MESSAGE):
            mv = self._map(seg.rstrip(b"\0").decode("ascii", "replace"))
        cap = len(mv) // SLOTS - SLOT_HEADER if mv is not None else -1
        if mv is None or total > cap:
            self.refused += 1
            return None
        base = slot * (SLOT_HEADER + cap)
        if SEQ.unpack_from(mv, base)[0] != seq:
            self.overrun += 1
            return None
        pos = base + SLOT_HEADER
        head_bytes = bytes(mv[pos:pos + head])
        pos += head
        shape = (head_bytes, tuple(lengths))
        spare, self._spare = self._spare, None
        if spare is not None and spare[0] == shape:  # made ahead: copy into its arrays
            msg = spare[1]
            for (slot_name, _), length in zip(self.fields, lengths, strict=True):
                memoryview(getattr(msg, slot_name)).cast("B")[:] = mv[pos:pos + length]
                pos += length
        else:
            try:
                msg = deserialize_message(head_bytes, self.key[1])
            except Exception:  # noqa: BLE001 - not a message of this type
                self.refused += 1
                return None
            for (slot_name, tc), length in zip(self.fields, lengths, strict=True):
                data = array(tc)
                data.frombytes(mv[pos:pos + length])
                setattr(msg, slot_name, data)
                pos += length
        self._shape = shape
        if SEQ.unpack_from(mv, base)[0] != seq:  # rewritten while it was copied
            self.overrun += 1
            return None
        if flags & STAMP:
            try:
                msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nsec
            except Exception:  # noqa: BLE001 - a type without a header
                self.refused += 1
                return None
        if flags & SWITCHED:
            self._dds_first = True
        return msg

    def prepare(self) -> None:
        """Make the next message ahead (the receiver thread, when idle): the head of the
        last one deserialized, arrays of its sizes allocated and touched, so that taking
        the next message of the same shape is one copy per array (no deserialization, no
        allocation, no page faults on the way)."""
        from rclpy.serialization import deserialize_message

        shape = self._shape
        if shape is None or (self._spare is not None and self._spare[0] == shape):
            return
        try:
            msg = deserialize_message(shape[0], self.key[1])
        except Exception:  # noqa: BLE001 - checked when it was taken; not again
            return
        for (slot_name, tc), length in zip(self.fields, shape[1], strict=True):
            setattr(msg, slot_name, array(tc, b"\0") * length)
        self._spare = (shape, msg)

    def _take_dds(self) -> None:
        """DDS's pending messages only after the publisher switched from DDS (the notice
        says so): else there are none of its, and the take would cost a wake-up."""
        if self._dds_first:
            self._dds_first = False
            super()._take_dds()

    def readable(self) -> None:
        """Take every notice waiting (the receiver thread), queue their messages."""
        if self.sock is None:
            return
        for _ in range(64):
            try:
                notice = self.sock.recv(512)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                return
            msg = self.take(notice)
            if msg is None:
                continue
            executor = self.executor()
            if executor is not None:
                self.offer(msg, executor)
