"""Shared-memory delivery: the directory, the names, the notice and slot formats.

Everything here is plain Python (no rclpy): which message types qualify, where their
files live, how a notice is laid out.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import re
import shutil
import stat
import struct
import tempfile
import threading
from typing import Any

__all__ = ["ENV", "MAX_MESSAGE", "PREPARE_AFTER_S", "RECHECK_S", "SLOTS", "alive",
           "directory", "large_fields", "make_directory", "next_id", "remove_directory",
           "remove_registration", "who_path",
           "topic_directory"]

#: the variable naming the directory of the Launcher's children (absent: delivery off)
ENV = "SUGARCOAT_SHM_DIR"
#: slots per publisher segment: a subscriber must copy a message out before this many
#: newer ones are written
SLOTS = 8
#: a subscription's next message is made ahead once its receiver thread was idle this
#: long (not at once: it would hold the GIL while the executor runs the callback)
PREPARE_AFTER_S = 0.002
#: the largest message (CDR head plus arrays) sent through shared memory; larger: DDS
MAX_MESSAGE = 256 * 1024 * 1024
#: how often a publisher re-reads the directory and the graph when nothing it watches moved
RECHECK_S = 1.0
#: the longest a socket path may be (sun_path is 108 bytes with its NUL)
SUN_PATH = 107
#: mapped segments kept per subscription (publishers it hears from), oldest unmapped first
MAPPED = 16

#: magic, version, arrays, flags, slot, seq, head length, total length, stamp sec and
#: nanosec (flag STAMP), segment name; then one length per array
NOTICE = struct.Struct("<4sBBBxHQQQiI32s")
SWITCHED = 1  # the publisher's previous message went to DDS: take DDS's first
STAMP = 2  # the head was serialized with a zero header stamp: the notice carries it
MAGIC = b"SGSH"
VERSION = 1
ARRAY_LEN = struct.Struct("<Q")
SEQ = struct.Struct("<Q")
SLOT_HEADER = 16  # the slot's sequence number, then padding
SEGMENT = re.compile(r"^p-(\d{1,10})-(\d{1,10})-(\d{1,10})\.shm$")
SOCKET = re.compile(r"^s-(\d{1,10})-(\d{1,10})\.sock$")
#: any file of one process in a topic's directory (its pid first)
OWNED = re.compile(r"^[ps]-(\d{1,10})-\d{1,10}(-\d{1,10})?\.(shm|sock|who)$")
TYPECODES = {"sequence<uint8>": "B", "sequence<int8>": "b"}
def directory() -> str | None:
    """The directory given in :data:`ENV`, when it is usable: an absolute path of a
    directory owned by this user, closed to others (0700), short enough for the socket
    paths under it. None otherwise (delivery off)."""
    path = os.environ.get(ENV, "")
    if not path or not os.path.isabs(path) or len(path) > SUN_PATH - 50:
        return None
    try:
        st = os.stat(path)
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.getuid() or st.st_mode & 0o077:
        return None
    return path


def make_directory() -> str:
    """A new private directory for one Launcher's children (in ``/dev/shm`` when it is
    there, else the temporary directory); the directories of Launchers that died without
    removing theirs are removed first."""
    base = "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) \
        else tempfile.gettempdir()
    prefix = f"sugarcoat-{os.getuid()}-"
    with contextlib.suppress(OSError):
        for name in os.listdir(base):
            m = re.match(rf"^{re.escape(prefix)}(\d+)-", name)
            if m and not alive(int(m.group(1))):
                shutil.rmtree(os.path.join(base, name), ignore_errors=True)
    return tempfile.mkdtemp(prefix=f"{prefix}{os.getpid()}-", dir=base)


def remove_directory(path: str | None) -> None:
    """Remove a directory made by :func:`make_directory` (no error when it is gone)."""
    if path:
        shutil.rmtree(path, ignore_errors=True)


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


_fields_cache: dict[Any, tuple[tuple[str, str], ...]] = {}


def large_fields(msg_type: Any) -> tuple[tuple[str, str], ...]:
    """``((slot name, array typecode), ...)`` of the top-level byte arrays of a message
    type (empty: the type is not sent through shared memory)."""
    got = _fields_cache.get(msg_type)
    if got is None:
        try:
            fields = msg_type.get_fields_and_field_types()
            slots = set(getattr(msg_type, "__slots__", ()))
        except Exception:  # noqa: BLE001 - not a rosidl message class
            fields, slots = {}, set()
        got = tuple((f"_{name}", TYPECODES[kind]) for name, kind in fields.items()
                    if kind in TYPECODES and f"_{name}" in slots)
        _fields_cache[msg_type] = got
    return got


def _type_name(msg_type: Any) -> str:
    return f"{msg_type.__module__}.{msg_type.__qualname__}"


def topic_directory(root: str, topic: str, msg_type: Any) -> str:
    """The sub-directory of ``root`` for (resolved topic name, message type)."""
    digest = hashlib.sha256(f"{topic}\0{_type_name(msg_type)}".encode()).hexdigest()[:24]
    return os.path.join(root, digest)


_counter_lock = threading.Lock()
_counter = 0


def next_id() -> int:
    global _counter
    with _counter_lock:
        _counter += 1
        return _counter


def who_path(sock_path: str) -> str:
    """The ``.who`` file beside a subscription's ``.sock`` (its node's name)."""
    return sock_path.removesuffix(".sock") + ".who"


def remove_registration(sock_path: str) -> None:
    """Remove a subscription's files, the socket first (no publisher counts it any more);
    no error for files already gone, nothing for an empty path."""
    if sock_path:
        for path in (sock_path, who_path(sock_path)):
            with contextlib.suppress(OSError):
                os.unlink(path)
