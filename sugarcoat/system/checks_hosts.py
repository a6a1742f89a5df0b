"""The checks of a split system: ``hosts``, each component's ``host``, ``on_host_lost``.

A file without ``hosts`` runs on one machine: a component's ``host`` is then an error (it
names a host that is not declared), and ``on_host_lost`` is a warning (it never runs).
"""

from __future__ import annotations

from typing import Any

__all__ = ["check_hosts"]


def _m(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def check_hosts(checker: Any) -> None:
    """Report unknown host names, components without a host, more than one main host and
    the problems of the ``on_host_lost`` actions.

    Args:
        checker: the :class:`~sugarcoat.system.checks.Checker` running the stages.
    """
    data = _m(checker.doc.data)
    hosts = _m(data.get("hosts"))
    mains = [name for name, host in hosts.items() if _m(host).get("main") is True]
    for extra in mains[1:]:
        checker.error(("hosts", extra, "main"), f"host '{extra}' is main, and so is "
                      f"'{mains[0]}'", "one host is main (without one: the first host)")
    names = ", ".join(map(str, hosts))
    for name, comp in checker.components.items():
        if not isinstance(comp, dict):
            continue
        host = comp.get("host")
        if host is None:
            if hosts:
                checker.error(("components", name), f"component '{name}' has no host, and "
                              "the file declares hosts", f"add 'host:' with one of: {names}",
                              key=True)
            continue
        if isinstance(host, str) and host not in hosts:
            hint = (checker.suggest(host, hosts, "hosts") if hosts else
                    "declare it under 'hosts:', or remove 'host:' to run on one machine")
            checker.error(("components", name, "host"), f"unknown host '{host}'", hint)
    lost = data.get("on_host_lost")
    if lost is None:
        return
    if not hosts:
        checker.rep.warn(("on_host_lost",), "on_host_lost never runs: the file declares no "
                         "hosts", "declare 'hosts:' or remove 'on_host_lost'",
                         stage="references", key=True)
    items = [(v, ("on_host_lost", i)) for i, v in enumerate(lost)] if isinstance(lost, list) \
        else [(lost, ("on_host_lost",))]
    for act, path in items:
        checker.check_action(act, path, owner=None, event_topics=set())
