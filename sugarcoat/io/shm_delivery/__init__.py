"""Shared-memory delivery: component processes of one Launcher hand each other large
messages through shared memory, beside DDS.

Through Fast DDS a 640×480 RGB ``Image`` between two processes costs ~1.5 ms even with
big shared-memory segments (docs/performance.md, P7): the copies are cheap, the wake-up
chain (Fast DDS's listener thread → rmw's wait set → the executor) is not. Between the
processes of one ``sugar run`` (processes mode) this module takes the DDS path out for
message types with a top-level byte array (``sequence<uint8>`` / ``sequence<int8>``:
``Image``, ``CompressedImage``, ``PointCloud2``, ``OccupancyGrid``, ``UInt8MultiArray``…):

- the Launcher makes a private directory (0700, in ``/dev/shm``) and gives its children
  its path in ``SUGARCOAT_SHM_DIR`` (:func:`make_directory`; ``launch.shm_delivery:
  false`` leaves it out);
- a subscription made through :func:`sugarcoat.io.intra_process.subscribe` in such a
  process binds a Unix datagram socket ``s-<pid>-<n>.sock`` in the topic's
  sub-directory (by resolved name and type), beside ``s-<pid>-<n>.who`` naming its node;
- a publisher (:class:`ShmPublisher`) sends a message through shared memory only when
  the subscriptions its DDS writer is matched with are exactly the registered ones: the
  writer's matched count equals the number of registered sockets, and the ROS graph's
  subscriptions of the topic are those nodes (so nobody outside is left out). It then
  writes the message into a slot of its own segment ``p-<pid>-<n>-<gen>.shm`` (the CDR of
  the message without its byte arrays, then the arrays as they are) and sends each
  subscriber a 64-byte notice; nothing goes to DDS. Otherwise the message goes to DDS
  only, where everyone takes it. A message is thus delivered once, never twice.
- The subscriber's receiver thread (one per process) copies the message out of the slot
  at once (one ``frombytes`` per array), checks the slot was not rewritten meanwhile
  (a sequence number written before and after: else the message is dropped, as an
  overflowing KEEP_LAST history would), and queues it on the subscription: the callback
  runs in the subscriber's executor thread, after what DDS still holds for it
  (:class:`~sugarcoat.io.intra_process.LocalSubscription`).

Boundaries (docs/internals.md): the eligibility rules of in-process delivery (plain,
volatile QoS; KEEP_LAST depth honoured by the queue); a subscriber that cannot keep up
loses messages once the publisher has written :data:`SLOTS` newer ones or its socket
buffer is full (counted); at a switch back to DDS one message may overtake the last one
sent through shared memory. Only processes of the same user that were given the
directory take part; every notice is checked (size, magic, slot, lengths within the
segment, a segment name of the publisher's pattern in the topic's directory).

rclpy is imported only inside functions (this module is importable without ROS).
"""

from __future__ import annotations

import os
import threading
from typing import Any

from sugarcoat.io.shm_delivery.layout import (
    ENV,
    SLOTS,
    directory,
    large_fields,
    make_directory,
    remove_directory,
    remove_registration,
    topic_directory,
)
from sugarcoat.io.shm_delivery.publisher import ShmPublisher
from sugarcoat.io.shm_delivery.subscription import ShmSubscription

__all__ = ["ENV", "SLOTS", "ShmPublisher", "ShmSubscription", "close_publisher", "directory",
           "large_fields", "make_directory", "registered", "remove_directory", "shm_publisher",
           "subscribe", "topic_directory", "unsubscribe"]

_lock = threading.Lock()
_subs: dict[int, ShmSubscription] = {}  # id(rclpy subscription) -> registration
_pubs: dict[int, ShmPublisher] = {}  # id(rclpy publisher) -> its shared-memory side
_receiver: Any = None


def shm_publisher(node: Any, publisher: Any) -> ShmPublisher | None:
    """A :class:`ShmPublisher` when this process was given a directory and the
    publisher's type and QoS can use it, else None."""
    root = directory()
    if root is None or not large_fields(publisher.msg_type):
        return None
    pub = ShmPublisher(node, publisher, root)
    if not pub.eligible:
        return None
    try:
        os.makedirs(pub.dir, mode=0o700, exist_ok=True)
    except OSError:
        return None
    with _lock:
        _pubs[id(publisher)] = pub
    return pub


def close_publisher(publisher: Any) -> None:
    """Forget the :class:`ShmPublisher` of an rclpy publisher (its segment is removed);
    no-op when it has none."""
    with _lock:
        pub = _pubs.pop(id(publisher), None)
    if pub is not None:
        pub.close()


def subscribe(node: Any, subscription: Any, callback: Any) -> bool:
    """Register an rclpy subscription (made with ``callback``) for shared-memory delivery
    when this process was given a directory and the type and QoS allow it."""
    global _receiver
    from sugarcoat.io.shm_delivery.receiver import Receiver

    root = directory()
    if root is None or not large_fields(subscription.msg_type):
        return False
    local = ShmSubscription(node, callback, root)
    if not local.attach(subscription) or not local.open():
        return False
    with _lock:
        if _receiver is None:
            _receiver = Receiver()
        _subs[id(subscription)] = local
        _receiver.add(local)
    return True


def unsubscribe(subscription: Any) -> None:
    """Unregister a subscription (no-op if it was not registered); its socket file is
    removed at once, the socket closed by the receiver thread."""
    with _lock:
        local = _subs.pop(id(subscription), None)
    if local is None:
        return
    remove_registration(local.path)
    if _receiver is not None:
        _receiver.remove(local)


def registered(subscription: Any) -> ShmSubscription | None:
    """The registration of an rclpy subscription, if any (tests, counters)."""
    with _lock:
        return _subs.get(id(subscription))
