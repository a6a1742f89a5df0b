"""The transport profile the Launcher gives its component processes (no ROS needed)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from sugarcoat.errors import LaunchError
from sugarcoat.launch import transport
from sugarcoat.launch.transport import (
    LARGE_SEGMENT,
    PROFILE_ENV,
    TransportProfile,
    applies,
    has_large_topics,
    profile_xml,
)

NS = "{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}"


@pytest.mark.parametrize(("env", "expected"), [
    ({}, "subnet"),
    ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}, "subnet"),
    ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}, "localhost"),
    ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_STATIC_PEERS": "10.0.0.2"}, None),
    ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}, None),
    ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT"}, None),
    ({"ROS_LOCALHOST_ONLY": "1"}, None),
    ({"FASTRTPS_DEFAULT_PROFILES_FILE": "/x.xml"}, None),
    ({"FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}, None),
    ({"RMW_FASTRTPS_USE_QOS_FROM_XML": "1"}, None),
    ({"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"}, None),
    ({"RMW_IMPLEMENTATION": "rmw_fastrtps_cpp"}, "subnet"),
])
def test_applies_only_where_the_user_did_not_configure_the_middleware(env, expected):
    assert applies(env) == expected
    assert applies(env, "default") is None


def _parse(text: str) -> ET.Element:
    return ET.fromstring(text.encode())  # noqa: S314 - our own generated text


def test_localhost_profile_is_what_rmw_does_without_its_extra_transports():
    root = _parse(profile_xml(True, 1000, 2000, shm=True, segment=LARGE_SEGMENT))
    descs = {d.findtext(f"{NS}transport_id"): d for d in root.iter(f"{NS}transport_descriptor")}
    assert set(descs) == {"sugar_udp", "sugar_shm"}
    udp = descs["sugar_udp"]
    assert udp.findtext(f"{NS}sendBufferSize") == "1000"
    assert udp.findtext(f"{NS}receiveBufferSize") == "2000"
    assert udp.findtext(f"{NS}maxInitialPeersRange") == "32"
    assert descs["sugar_shm"].findtext(f"{NS}segment_size") == str(LARGE_SEGMENT)
    rtps = root.find(f"{NS}participant/{NS}rtps")
    assert rtps is not None and rtps.findtext(f"{NS}useBuiltinTransports") == "false"
    peers = rtps.find(f"{NS}builtin/{NS}initialPeersList")
    assert peers is not None and "127.0.0.1" in ET.tostring(peers).decode()


def test_subnet_profile_keeps_multicast_discovery():
    root = _parse(profile_xml(False))
    assert root.find(f".//{NS}initialPeersList") is None
    assert root.find(f".//{NS}metatrafficUnicastLocatorList") is None
    assert root.find(f".//{NS}sendBufferSize") is None  # no size: the middleware's


def test_buffers_never_exceed_the_kernel_maximum(monkeypatch):
    monkeypatch.setattr(transport, "_sysctl", lambda name: 1_000_000)
    assert transport._buffer_sizes() == (1_000_000, 1_000_000)
    monkeypatch.setattr(transport, "_sysctl", lambda name: None)
    assert transport._buffer_sizes() == (None, None)
    monkeypatch.setattr(transport, "_sysctl", lambda name: 64 * 1024 * 1024)
    assert transport._buffer_sizes() == (4 * 1024 * 1024, 4 * 1024 * 1024)


def test_environment_of_a_child_and_cleanup():
    prof = TransportProfile("auto")
    env = prof.environment({"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_DOMAIN_ID": "7"})
    path = Path(env[PROFILE_ENV])
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT"
    assert env["ROS_DOMAIN_ID"] == "7"
    assert path.is_file() and "sugar_shm" in path.read_text()
    assert (path.parent.stat().st_mode & 0o777) == 0o700
    sub = prof.environment({})
    assert "ROS_AUTOMATIC_DISCOVERY_RANGE" not in sub and sub[PROFILE_ENV] != str(path)
    prof.close()
    assert not path.exists()


def test_user_settings_are_passed_on_untouched():
    user = {"FASTRTPS_DEFAULT_PROFILES_FILE": "/mine.xml",
            "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    prof = TransportProfile("auto")
    assert prof.environment(user) == user
    assert TransportProfile("default").environment({"A": "1"}) == {"A": "1"}
    prof.close()


def test_unknown_mode_is_refused():
    with pytest.raises(LaunchError, match="unknown transport mode"):
        TransportProfile("fast")


def test_large_topics_choose_large_segments():
    assert has_large_topics([type("S", (), {"inputs": [{"msg_type": "Image"}],
                                            "outputs": []})()])
    assert not has_large_topics([type("S", (), {"inputs": [{"msg_type": "Float32"}],
                                                "outputs": None})()])
    assert TransportProfile(large=True).segment == LARGE_SEGMENT
    assert TransportProfile("large").segment == LARGE_SEGMENT
    assert TransportProfile().segment is None


def test_participant_ids_skip_recent_and_busy_ones():
    """Each spawn gets a participant id that no recent spawn had and whose unicast ports
    are free (a respawned process must not take the killed one's ports)."""
    import socket

    from sugarcoat.launch import transport

    prof = TransportProfile("auto", children=2)
    env = {"ROS_DOMAIN_ID": "231"}
    first = [prof.next_participant_id(env) for _ in range(3)]
    assert first == [transport.PARTICIPANT_IDS, transport.PARTICIPANT_IDS - 1,
                     transport.PARTICIPANT_IDS - 2]
    # the next free id below is taken by another process: it is skipped
    busy = first[-1] - 1
    port = 7400 + 250 * 231 + 10 + 2 * busy
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("0.0.0.0", port))
        got = prof.next_participant_id(env)
    assert got == busy - 1
    ids = [got] + [prof.next_participant_id(env) for _ in range(transport.QUARANTINE + 2)]
    assert len(set(ids)) == len(ids)  # none given twice within the quarantine
    text = Path(prof.environment(env, participant_id=got)[PROFILE_ENV]).read_text()
    assert f"<participantID>{got}</participantID>" in text
    prof.close()


def test_children_announce_every_half_second():
    """Fast DDS drops the answers to a participant's first announcement: a new process
    learns of a peer from the peer's next periodic one, so the period is ours to keep short."""
    prof = TransportProfile("auto")
    root = ET.parse(prof.path(localhost=True)).getroot()
    period = root.find(f".//{NS}leaseAnnouncement")
    assert period is not None
    got = int(period.find(f"{NS}sec").text) + int(period.find(f"{NS}nanosec").text) / 1e9
    assert got == transport.ANNOUNCE == 0.5
    prof.close()


def test_adopt_gives_this_process_the_profile_and_children_the_users_environment():
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_DOMAIN_ID": "9"}
    assert transport.adopt("auto", env=env) == "localhost"
    own = env[PROFILE_ENV]
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT"
    root = ET.parse(own).getroot()
    assert root.find(f".//{NS}participantID") is None  # Fast DDS picks the launcher's
    assert root.find(f".//{NS}leaseAnnouncement") is not None
    assert transport.adopt("auto", env=env) is None and env[PROFILE_ENV] == own  # once
    # the user's environment again, for the children: their own profile, not the launcher's
    assert transport.original_environment(env) == {
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_DOMAIN_ID": "9"}
    prof = TransportProfile("auto")
    child = prof.environment(env, participant_id=5)
    assert child[PROFILE_ENV] != own and "<participantID>5<" in Path(
        child[PROFILE_ENV]).read_text()
    assert child["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT"
    assert transport.OWN_PROFILE_ENV not in child and transport.OWN_RANGE_ENV not in child
    prof.close()


@pytest.mark.parametrize("env", [
    {"FASTRTPS_DEFAULT_PROFILES_FILE": "/mine.xml"},
    {"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"},
    {"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"},
])
def test_adopt_leaves_a_configured_middleware_alone(env):
    before = dict(env)
    assert transport.adopt("auto", env=env) is None
    assert env == before
    assert transport.adopt("default", env={}) is None


def test_adopt_in_the_subnet_range_keeps_the_range():
    env: dict[str, str] = {}
    assert transport.adopt("auto", large=True, env=env) == "subnet"
    assert "ROS_AUTOMATIC_DISCOVERY_RANGE" not in env
    assert str(LARGE_SEGMENT) in Path(env[PROFILE_ENV]).read_text()
    assert transport.original_environment(env) == {}


def test_is_large_topic_reads_descriptions_and_system_file_topics():
    from types import SimpleNamespace

    from sugarcoat.launch.transport import is_large_topic

    assert is_large_topic({"name": "/cam", "msg_type": "Image"})
    assert is_large_topic(SimpleNamespace(name="/cloud", msg_type="PointCloud2"))
    assert not is_large_topic({"name": "/level", "msg_type": "Float32"})
    assert not is_large_topic(SimpleNamespace(name="/x"))  # no type: not large
    assert not is_large_topic("Image")  # neither a mapping nor a topic
