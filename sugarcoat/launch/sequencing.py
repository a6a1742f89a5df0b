"""Ordered bring-up and shutdown over a :class:`LifecycleDriver` (mode-agnostic).

Bring-up: every component is configured at once; a component is activated as soon as it
is INACTIVE and all its ``depends_on`` are ACTIVE (no level barriers: independent chains
come up concurrently). Readiness is the state the component reports through the driver,
never a sleep. One deadline covers the whole bring-up. A failed configure/activate that the
component retries by itself (:mod:`sugarcoat.launch.retry_wait`) is waited out: its
success continues the bring-up, its give-up fails it.

Shutdown: a component is taken down (deactivate → cleanup → shutdown) once every component
that depends on it is down — the reverse of the bring-up order — again concurrently where
the graph allows, within one deadline.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Iterable
from concurrent.futures import Future
from typing import Any

from sugarcoat.errors import ActivationTimeoutError, LaunchError
from sugarcoat.launch.lifecycle_driver import LifecycleDriver
from sugarcoat.launch.ordering import DependencyGraph
from sugarcoat.launch.retry_wait import RetryWatch
from sugarcoat.limits import MAX_WAIT_S
from sugarcoat.protocol.lifecycle import TRANSIENT_STATES

__all__ = ["bring_up", "take_down", "shut_down"]

_log = logging.getLogger("sugarcoat.launch.sequencing")
_TRANSITION_STATES = TRANSIENT_STATES


def bring_up(
    graph: DependencyGraph,
    driver: LifecycleDriver,
    to_activate: Iterable[str],
    timeout: float,
    abort: Callable[[], LaunchError | None] | None = None,
    on_active: Callable[[str], None] | None = None,
    retries: RetryWatch | None = None,
) -> dict[str, float]:
    """Configure every component of ``graph``, activate ``to_activate`` in order.

    Args:
        graph: the components and their dependencies.
        driver: performs the transitions.
        to_activate: components to bring to ACTIVE (their dependencies are added); the
            others stop at INACTIVE.
        timeout: seconds for the whole bring-up.
        abort: polled while waiting; a returned error ends the bring-up with it (e.g. a
            component process exited, or a signal arrived).
        on_active: called with each component's name once it is ACTIVE.
        retries: after a failed configure/activate, whether the component retries it by
            itself (:mod:`sugarcoat.launch.retry_wait`): the bring-up then waits for the
            outcome instead of failing at once, the deadline moved to the component's retry
            schedule (retries × 1/fallback_rate) plus ``timeout`` from then, at most
            :data:`sugarcoat.limits.MAX_WAIT_S`.

    Returns:
        ``{name: monotonic time it reached its target state}``.

    Raises:
        ActivationTimeoutError: a component did not reach its target state in time; the
            error names the first such component whose dependencies were ready, and the
            state it was stuck in.
        LaunchError: a transition failed (after the component's own retries, if any), or
            ``abort`` returned an error.
    """
    targets = graph.closure(to_activate)
    deadline = time.monotonic() + timeout
    wake = threading.Condition()
    phase: dict[str, str] = dict.fromkeys(graph.names, "configuring")
    futures: dict[str, tuple[str, Future[bool]]] = {}
    reached: dict[str, float] = {}
    retrying: dict[str, str] = {}  # name -> the transition it retries by itself

    def notify(_f: Any) -> None:
        with wake:
            wake.notify_all()

    def submit(name: str, label: str) -> None:
        remaining = max(0.05, deadline - time.monotonic())
        fut = driver.transition(name, label, timeout=remaining)
        futures[name] = (label, fut)
        fut.add_done_callback(notify)

    def reached_goal(name: str, label: str) -> None:
        if label == "configure":
            phase[name] = "inactive"
            if name not in targets:
                reached[name] = time.monotonic()
        else:
            phase[name] = "active"
            reached[name] = time.monotonic()
            if on_active is not None:
                on_active(name)

    for name in graph.order():
        submit(name, "configure")
    while True:
        for name, (label, fut) in list(futures.items()):
            if not fut.done():
                continue
            del futures[name]
            try:
                ok = fut.result()
            except Exception as exc:
                raise LaunchError(
                    f"component {name!r} failed to {label}: {exc}", path=f"components.{name}"
                ) from exc
            if ok:
                reached_goal(name, label)
            elif retries is not None and retries.outcome(name, label) == "retrying":
                retrying[name] = label  # it tries again by itself: wait for the outcome,
                # over its retry schedule plus one more timeout (bounded by limits.py)
                extra = min(MAX_WAIT_S, retries.budget(name) + timeout)
                deadline = max(deadline, time.monotonic() + extra)
            elif driver.state(name) in _TRANSITION_STATES:
                # its request ran out of time (it was given what was left of the
                # deadline) while the component is still inside the callback: a timeout,
                # not a refusal, even when the request's own timer fired first
                raise _timeout_error(graph, driver, phase, targets, timeout, retrying)
            else:
                raise _failed(name, label, driver, retries)
        for name, label in list(retrying.items()):
            state = driver.state(name)
            if state == "active" or (label == "configure" and state == "inactive"):
                del retrying[name]
                reached_goal(name, label)
                if label == "configure" and state == "active" and name in targets:
                    reached_goal(name, "activate")  # healed straight to ACTIVE
            elif retries is None or retries.outcome(name, label) != "retrying":
                raise _failed(name, label, driver, retries)
        active = {n for n, p in phase.items() if p == "active"}
        for name in graph.order():
            if (
                name in targets
                and phase[name] == "inactive"
                and graph.ready_to_activate(name, active)
            ):
                phase[name] = "activating"
                submit(name, "activate")
        if len(reached) == len(graph.names):
            return reached
        if abort is not None:
            err = abort()
            if err is not None:
                raise err
        now = time.monotonic()
        if now >= deadline:
            raise _timeout_error(graph, driver, phase, targets, timeout, retrying)
        with wake:
            if not any(f.done() for _, f in futures.values()):
                wake.wait(timeout=min(0.05, deadline - now))


def _failed(name: str, label: str, driver: LifecycleDriver,
            retries: RetryWatch | None) -> LaunchError:
    attempts = retries.attempts(name, label) if retries is not None else 0
    tried = f" after {attempts} attempts" if attempts > 1 else ""
    return LaunchError(
        f"component {name!r} failed to {label}{tried} (state: {driver.state(name)})",
        path=f"components.{name}",
        hint="see the component's log for the reason",
    )


def _timeout_error(
    graph: DependencyGraph,
    driver: LifecycleDriver,
    phase: dict[str, str],
    targets: set[str],
    timeout: float,
    retrying: dict[str, str] | None = None,
) -> ActivationTimeoutError:
    active = {n for n, p in phase.items() if p == "active"}
    stuck = [n for n in graph.order() if phase[n] != ("active" if n in targets else "inactive")]
    states = {n: driver.state(n) for n in stuck}
    own_fault = [n for n in stuck if phase[n] == "configuring"
                 or graph.ready_to_activate(n, active)]
    # a component caught inside a transition is the clearest culprit; then one that
    # never answered; then one merely waiting for its dependencies
    culprit = next((n for n in own_fault if states[n] in _TRANSITION_STATES),
                   own_fault[0] if own_fault else stuck[0])
    state = states[culprit]
    waiting = [n for n in stuck if n != culprit]
    msg = (
        f"component {culprit!r} is not ACTIVE after {timeout:g} s "
        f"(stuck in state {state!r})"
    )
    if retrying and culprit in retrying:
        msg += f" while retrying its failed {retrying[culprit]}"
    if waiting:
        msg += f"; also not ready: {', '.join(waiting)}"
    return ActivationTimeoutError(
        msg,
        component=culprit,
        state=state,
        path=f"components.{culprit}",
        hint="raise launch.activation_timeout, or look at why it hangs in that state",
    )


def take_down(driver: LifecycleDriver, name: str, timeout: float) -> bool:
    """Deactivate → cleanup → shutdown one component, from whatever state it is in."""
    deadline = time.monotonic() + timeout
    getter = driver.get_state_now
    state = driver.state(name)
    if state in _TRANSITION_STATES:
        _log.warning("%s is stuck in %s: it cannot be shut down in order", name, state)
        return False  # stuck inside a callback: it cannot answer; the caller escalates
    if state not in ("active", "inactive", "unconfigured", "finalized"):
        state = getter(name, min(1.0, timeout)) or getter(name, min(1.0, timeout))
    if state is None:
        _log.warning("%s does not answer get_state: it cannot be shut down in order", name)
        return False
    steps = {
        "active": ["deactivate", "cleanup", "shutdown"],
        "inactive": ["cleanup", "shutdown"],
        "unconfigured": ["shutdown"],
        "finalized": [],
    }.get(state, ["shutdown"])

    def run(label: str) -> bool:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return False
        ok = driver.transition_now(name, label, remaining)
        if not ok:
            _log.warning("%s: %s failed (state %s)", name, label, driver.state(name))
        return bool(ok)

    for label in steps:
        if label == "shutdown" or not run(label):
            return run("shutdown")
    return True


def shut_down(
    graph: DependencyGraph,
    submit: Callable[[str], Future[bool]],
    timeout: float,
    skip: Callable[[str], bool] | None = None,
    escalated: threading.Event | None = None,
) -> list[str]:
    """Take every component down in reverse dependency order within ``timeout``.

    Args:
        graph: the components.
        submit: starts taking one component down; its future says whether it ended cleanly.
        timeout: seconds for everything.
        skip: components for which nothing is to be done (already gone).
        escalated: when set, stop waiting at once.

    Returns:
        The names that did not go down cleanly in time.
    """
    deadline = time.monotonic() + timeout
    done: set[str] = set()
    failed: list[str] = []
    running: dict[str, Future[bool]] = {}
    wake = threading.Event()
    for name in graph.names:
        if skip is not None and skip(name):
            done.add(name)
    while len(done) < len(graph.names):
        wake.clear()  # before looking: a completion from now on wakes the wait below
        # collect what finished first, so what it unblocks is submitted in this same pass
        # (one poll period per level of a dependency chain would add up)
        for name, fut in list(running.items()):
            if fut.done():
                del running[name]
                done.add(name)
                try:
                    ok = fut.result()
                except Exception:
                    ok = False
                if not ok:
                    failed.append(name)
        for name in graph.shutdown_order():
            if name in done or name in running:
                continue
            if graph.ready_to_stop(name, done):
                fut = submit(name)
                fut.add_done_callback(lambda _f: wake.set())
                running[name] = fut
        if len(done) == len(graph.names):
            break
        if time.monotonic() >= deadline or (escalated is not None and escalated.is_set()):
            failed.extend(n for n in graph.names if n not in done)
            break
        if not any(f.done() for f in running.values()):
            wake.wait(min(0.05, max(0.0, deadline - time.monotonic())))
    return failed
