"""The DDS transport the Launcher gives the component processes it starts.

Measured (docs/performance.md, P4 and P7): Fast DDS's defaults make a process that
replaces a SIGKILLed one hard to reach for 1.5–3.5 s when shared memory is involved, and
a 640×480 RGB Image (921 KB) takes 13 ms between two processes, because it does not fit
the 512 KB shared-memory segments and goes over UDP fragments through 208 KB socket
buffers. The children's profile: **UDPv4 with 4 MB socket buffers** (capped by
``net.core.rmem_max`` / ``wmem_max``) **plus shared memory**, with 16 MB segments when the
system has large-message topics (P7: 12.6 → 1.4 ms). UDP-only children were measured too:
an outside subscriber then took ~3 s to see a restarted child's data (docs/performance.md).

``TransportProfile.environment()`` returns the environment of a child: the parent's, plus
``FASTRTPS_DEFAULT_PROFILES_FILE`` pointing at a profile written by :class:`TransportProfile`.
Discovery ranges:

- default / ``SUBNET``: the profile sets the transport only; discovery stays multicast.
- ``LOCALHOST``: rmw_fastrtps would add its own shared-memory transport to any profile, so
  the child gets ``ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT`` and the profile does what
  rmw does for LOCALHOST (no multicast discovery, ``127.0.0.1`` as initial peer, 32
  participant ids probed), with UDP bound to the loopback interface.

Left untouched (the user's settings win, passed on as they are): any
``FASTRTPS_DEFAULT_PROFILES_FILE`` / ``FASTDDS_*`` / ``RMW_FASTRTPS_*`` variable, another
``RMW_IMPLEMENTATION``, ``ROS_AUTOMATIC_DISCOVERY_RANGE`` ``OFF`` or ``SYSTEM_DEFAULT``,
``LOCALHOST`` with ``ROS_STATIC_PEERS``, and ``ROS_LOCALHOST_ONLY=1``; also ``mode="default"``.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterable, Mapping, MutableMapping
from pathlib import Path
from typing import Any

__all__ = [
    "TransportProfile", "applies", "profile_xml", "TRANSPORT_MODES", "LARGE_TYPES",
    "is_large_topic",
    "LARGE_SEGMENT", "has_large_topics", "PARTICIPANT_IDS", "QUARANTINE", "ANNOUNCE",
    "adopt", "original_environment", "OWN_PROFILE_ENV", "OWN_RANGE_ENV",
]

#: ``auto``: the profile above when the environment allows it, with large shared-memory
#: segments when the system has large-message topics (:data:`LARGE_TYPES`); ``large``: the
#: same, large segments always; ``default``: the middleware's own defaults (the parent's
#: environment, unchanged).
TRANSPORT_MODES = ("auto", "large", "default")
#: message types that make ``auto`` use :data:`LARGE_SEGMENT` shared-memory segments
LARGE_TYPES = frozenset({"Image", "CompressedImage", "PointCloud2", "OccupancyGrid",
                         "sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage",
                         "sensor_msgs/msg/PointCloud2", "nav_msgs/msg/OccupancyGrid"})
#: bytes of a large shared-memory segment (the 921 KB Image fits; Fast DDS's default 512 KB)
LARGE_SEGMENT = 16 * 1024 * 1024
PROFILE_ENV = "FASTRTPS_DEFAULT_PROFILES_FILE"
_USER_PREFIXES = ("FASTDDS_", "FASTRTPS_", "RMW_FASTRTPS_")
_BUFFER = 4 * 1024 * 1024
_LOCALHOST_PEERS_RANGE = 32  # what rmw_fastrtps uses for LOCALHOST
#: participant ids given to the children (1..this: within the LOCALHOST probe range)
PARTICIPANT_IDS = _LOCALHOST_PEERS_RANGE - 1
#: how many of the latest given ids are not given again (their process may have just died)
QUARANTINE = 8
#: seconds between the participant announcements of the launcher's processes (Fast DDS's
#: default 3 s). A participant drops the answers its peers send to its first announcement
#: (Fast DDS 2.14 announces before it registers its receivers), so it learns of each peer
#: only from that peer's next periodic announcement: this period bounds how long a process
#: that just started waits for the launcher and its siblings (docs/performance.md, P4).
ANNOUNCE = 0.5
#: set by :func:`adopt` in the launcher's own process: the profile it gave the process
OWN_PROFILE_ENV = "SUGARCOAT_OWN_PROFILE"
#: set by :func:`adopt` when it replaced ``ROS_AUTOMATIC_DISCOVERY_RANGE``: the user's value
OWN_RANGE_ENV = "SUGARCOAT_OWN_RANGE"
# the RTPS well-known ports: 7400 + 250 * domain + offset + 2 * participant id
_PORT_BASE, _DOMAIN_GAIN, _ID_GAIN, _META_UNICAST, _USER_UNICAST = 7400, 250, 2, 10, 11


def _domain_of(env: Mapping[str, str]) -> int:
    try:
        return max(0, int(env.get("ROS_DOMAIN_ID", "0") or 0))
    except ValueError:
        return 0


def _ports_free(domain: int, participant_id: int) -> bool:
    """True when both unicast UDP ports of ``participant_id`` can be bound now."""
    import socket

    base = _PORT_BASE + _DOMAIN_GAIN * domain + _ID_GAIN * participant_id
    for port in (base + _META_UNICAST, base + _USER_UNICAST):
        if port > 65535:
            return False
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            try:
                sock.bind(("0.0.0.0", port))  # noqa: S104 - a probe, closed at once
            except OSError:
                return False
    return True


def _sysctl(name: str) -> int | None:
    try:
        return int(Path(f"/proc/sys/net/core/{name}").read_text().strip())
    except (OSError, ValueError):
        return None


def _buffer_sizes() -> tuple[int | None, int | None]:
    """(send, receive) socket buffer sizes: 4 MB, or the kernel's maximum when lower.

    None where the maximum cannot be read (the middleware's default is kept): Fast DDS
    refuses to start a transport whose buffer size the kernel does not grant.
    """
    out: list[int | None] = []
    for name in ("wmem_max", "rmem_max"):
        top = _sysctl(name)
        out.append(None if top is None else min(_BUFFER, top))
    return out[0], out[1]


def profile_xml(localhost: bool, send_buffer: int | None = None,
                receive_buffer: int | None = None, announce: float | None = None,
                shm: bool = False, segment: int | None = None,
                participant_id: int | None = None) -> str:
    """The Fast DDS XML profile text: UDPv4 (``shm``: and shared memory, Fast DDS's default
    segment size); ``localhost``: LOCALHOST discovery; ``announce``: seconds between
    participant announcements (Fast DDS's default 3 s); ``segment``: shared-memory segment
    size in bytes (Fast DDS's default 512 KB); ``participant_id``: the participant id the
    process starts from (its ports; Fast DDS moves up to free ones when they are taken)."""
    extra = ""
    if send_buffer:
        extra += f"<sendBufferSize>{int(send_buffer)}</sendBufferSize>"
    if receive_buffer:
        extra += f"<receiveBufferSize>{int(receive_buffer)}</receiveBufferSize>"
    builtin = ""
    periods = ""
    if announce:
        sec, nsec = int(announce), int(round((announce - int(announce)) * 1e9))
        periods = (f"<discovery_config><leaseAnnouncement><sec>{sec}</sec><nanosec>{nsec}"
                   "</nanosec></leaseAnnouncement></discovery_config>")
    if localhost:
        extra += (f"<maxInitialPeersRange>{_LOCALHOST_PEERS_RANGE}</maxInitialPeersRange>"
                  "<interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>")
        loopback = "<locator><udpv4><address>127.0.0.1</address></udpv4></locator>"
        builtin = (f"<metatrafficUnicastLocatorList>{loopback}"
                   f"</metatrafficUnicastLocatorList><initialPeersList>{loopback}"
                   "</initialPeersList>")
    if builtin or periods:
        builtin = f"<builtin>{periods}{builtin}</builtin>"
    seg = f"<segment_size>{int(segment)}</segment_size>" if segment else ""
    pid = f"<participantID>{int(participant_id)}</participantID>" \
        if participant_id is not None else ""
    shm_desc = ("    <transport_descriptor><transport_id>sugar_shm</transport_id><type>SHM</type>"
                f"{seg}</transport_descriptor>\n") if shm else ""
    shm_use = "<transport_id>sugar_shm</transport_id>" if shm else ""
    return (
        '<?xml version="1.0" encoding="UTF-8" ?>\n'
        '<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">\n'
        "  <transport_descriptors>\n"
        f"{shm_desc}"
        "    <transport_descriptor><transport_id>sugar_udp</transport_id><type>UDPv4</type>"
        f"{extra}</transport_descriptor>\n"
        "  </transport_descriptors>\n"
        '  <participant profile_name="sugarcoat" is_default_profile="true">\n'
        f"    <rtps>{pid}{builtin}<userTransports>{shm_use}<transport_id>sugar_udp</transport_id>"
        "</userTransports><useBuiltinTransports>false</useBuiltinTransports></rtps>\n"
        "  </participant>\n"
        "</profiles>\n"
    )


def _range_of(env: Mapping[str, str]) -> str | None:
    """The discovery range the profile applies for (``subnet``/``localhost``), or None."""
    if env.get("ROS_LOCALHOST_ONLY", "") == "1":
        return None  # deprecated switch; rcl gives it precedence over everything
    rng = env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "")
    if rng in ("", "SUBNET"):
        return "subnet"
    if rng == "LOCALHOST" and not env.get("ROS_STATIC_PEERS", "").strip():
        return "localhost"
    return None  # OFF, SYSTEM_DEFAULT, static peers, or a value rcl would warn about


def applies(env: Mapping[str, str], mode: str = "auto") -> str | None:
    """The range our profile is used for in ``env`` (None: ``env`` is passed on as is)."""
    if mode == "default":
        return None
    if any(k.startswith(_USER_PREFIXES) for k in env):
        return None
    if env.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp") not in ("", "rmw_fastrtps_cpp"):
        return None
    return _range_of(env)


class TransportProfile:
    """Writes the profiles into a private temporary directory (0700), removed on close.

    Args:
        mode: one of :data:`TRANSPORT_MODES`.
        announce: seconds between participant announcements (default :data:`ANNOUNCE`;
            None: Fast DDS's 3 s).
        shm: shared memory beside UDP (the children: messages that fit a segment go
            through it; the launcher: False, UDP only).
        large: large-message topics in the system (``auto``: :data:`LARGE_SEGMENT`).
        children: how many processes the launcher supervises (see
            :meth:`next_participant_id`).
    """

    def __init__(self, mode: str = "auto", announce: float | None = ANNOUNCE,
                 shm: bool = True, large: bool = False, children: int = 0) -> None:
        if mode not in TRANSPORT_MODES:
            from sugarcoat.errors import LaunchError

            raise LaunchError(f"unknown transport mode {mode!r}", expected=list(TRANSPORT_MODES),
                              got=mode)
        self.mode = mode
        self.announce = announce
        self.shm = shm
        self.segment = LARGE_SEGMENT if shm and (large or mode == "large") else None
        self.children = max(0, int(children))
        self._dir: str | None = None
        self._given: list[int] = []  # participant ids given, the latest last

    def next_participant_id(self, env: Mapping[str, str] | None = None) -> int | None:
        """The participant id of the next process spawned: a free one (its two unicast UDP
        ports can be bound now) that none of the last :data:`QUARANTINE` processes spawned
        had (plus one per child: ids of processes still starting), the highest first
        (Fast DDS gives processes without an id the lowest free ones); None when there is
        none (Fast DDS chooses).

        A process that replaces a SIGKILLed one would otherwise take the dead one's id and
        so its UDP and shared-memory ports: its long-lived peers then keep sending into the
        dead process's shared-memory port for 2–4 s (P4: raw rclpy, multicast range, after
        kill -9 → first answer 2.6–4.0 s with the same id, 0.3–1.0 s with another).
        """
        domain = _domain_of(os.environ if env is None else env)
        keep = QUARANTINE + self.children
        recent = set(self._given[-keep:])
        for pid in range(PARTICIPANT_IDS, 0, -1):
            if pid not in recent and _ports_free(domain, pid):
                self._given = [*self._given[-keep:], pid]
                return pid
        return None

    def path(self, localhost: bool, participant_id: int | None = None) -> str:
        """The profile file for the range (written on first use)."""
        if self._dir is None:
            self._dir = tempfile.mkdtemp(prefix="sugar-transport-")
        stem = "localhost" if localhost else "subnet"
        if participant_id is not None:
            stem += f"-{int(participant_id)}"
        path = Path(self._dir) / f"{stem}.xml"
        if not path.exists():
            path.write_text(profile_xml(localhost, *_buffer_sizes(), announce=self.announce,
                                        shm=self.shm, segment=self.segment,
                                        participant_id=participant_id), encoding="utf-8")
        return str(path)

    def environment(self, base: Mapping[str, str] | None = None,
                    participant_id: int | None = None) -> dict[str, str]:
        """The environment of a child process (a copy of ``base`` or ``os.environ``);
        ``participant_id``: the id its participant starts from (:meth:`next_participant_id`)."""
        env = original_environment(os.environ if base is None else base)
        rng = applies(env, self.mode)
        if rng is None:
            return env
        env[PROFILE_ENV] = self.path(rng == "localhost", participant_id)
        if rng == "localhost":
            env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SYSTEM_DEFAULT"
        return env

    def close(self) -> None:
        """Remove the profile files."""
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None


def original_environment(env: Mapping[str, str]) -> dict[str, str]:
    """A copy of ``env`` without what :func:`adopt` changed in it (the user's environment:
    what the launcher's children start from)."""
    out = dict(env)
    own = out.pop(OWN_PROFILE_ENV, None)
    user_range = out.pop(OWN_RANGE_ENV, None)
    if own is None:
        return out
    if out.get(PROFILE_ENV) == own:
        del out[PROFILE_ENV]
    if user_range is not None:
        out["ROS_AUTOMATIC_DISCOVERY_RANGE"] = user_range
    return out


_ADOPTED: list[TransportProfile] = []  # the launcher process's profile (kept for its life)


def adopt(mode: str = "auto", large: bool = False,
          env: MutableMapping[str, str] | None = None) -> str | None:
    """Give this process the transport of the launcher's children (without a participant
    id): the launcher's own participant then announces itself every :data:`ANNOUNCE` s,
    so the processes it starts (and the CLI's control clients) find it within that time
    instead of Fast DDS's 3 s.

    The profile is process-wide (Fast DDS reads it when the process's first participant
    is made): call this first thing in a process that is the launcher's own (``sugar
    run``), before any ROS use. The user's settings win as in :func:`applies` (then nothing
    is changed); :func:`original_environment` undoes the change for the children.

    Returns:
        The range applied (``subnet``/``localhost``), or None when nothing was changed.
    """
    env = os.environ if env is None else env
    if OWN_PROFILE_ENV in env:
        return None
    rng = applies(env, mode)
    if rng is None:
        return None
    profile = TransportProfile(mode, large=large)
    path = profile.path(rng == "localhost")
    _ADOPTED.append(profile)
    import atexit

    atexit.register(profile.close)
    env[OWN_PROFILE_ENV] = path
    env[PROFILE_ENV] = path
    if rng == "localhost":
        env[OWN_RANGE_ENV] = env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "")
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SYSTEM_DEFAULT"
    return rng


def is_large_topic(topic: Any) -> bool:
    """True when a topic (a description's mapping or a system file's topic) has a type of
    :data:`LARGE_TYPES`."""
    kind = topic.get("msg_type") if isinstance(topic, Mapping) else getattr(topic, "msg_type",
                                                                            None)
    return kind in LARGE_TYPES


def has_large_topics(specs: Iterable[Any]) -> bool:
    """True when a component description has an input or output of :data:`LARGE_TYPES`."""
    return any(is_large_topic(topic) for spec in specs
               for topic in [*(getattr(spec, "inputs", None) or []),
                             *(getattr(spec, "outputs", None) or [])])
