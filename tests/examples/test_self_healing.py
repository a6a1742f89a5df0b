"""examples/systems/self_healing.yaml does every step its comments describe, in order,
within 20 s of ``sugar run`` starting, in both modes: its own ``fix()`` is tried, then a
restart runs *as a fallback step* and brings flaky back, and when the fault returns and
neither helps, the fallbacks give up and the ``on_giveup`` log runs — once.

Seen from outside on /rosout: every line comes from the flaky node, so they arrive in the
order they were written.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.examples.observe import run_and_observe

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "systems" / "self_healing.yaml"
LOG = "rcl_interfaces/msg/Log"
BOUND_S = 20.0


def _line(text: str, exact: bool = False):  # noqa: ANN202
    if exact:
        return lambda m: m.name == "flaky" and m.msg == text
    return lambda m: m.name == "flaky" and text in m.msg


STEPS = [
    ("/rosout", LOG, _line("flaky: fix() did not help"), "1. fix() tried"),
    ("/rosout", LOG, _line("fallback on_component_fail[1] recovered the component"),
     "2. the restart, as the fallback's second step, recovered flaky"),
    ("/rosout", LOG, _line("flaky: restarted, but the fault is still there"),
     "3. worn out: a restart no longer helps"),
    ("/rosout", LOG, _line("fallback on_component_fail exhausted: giving up"),
     "4. the fallbacks gave up"),
    ("/rosout", LOG, _line("flaky gave up", exact=True), "5. the on_giveup log ran"),
]


@pytest.mark.parametrize("mode", ["processes", "threads"])
def test_self_healing_reaches_every_step_in_order(mode: str) -> None:
    run = run_and_observe([str(EXAMPLE), "--no-live", "--mode", mode, "--duration", "40"],
                          STEPS, timeout=BOUND_S + 5.0, linger=1.5)
    assert run.observed, run.why()
    assert run.returncode == 0, run.output[-3000:]
    assert "Traceback" not in run.output
    times = [run.first_seen[what] for *_, what in STEPS]
    when = {w: round(t - run.started, 2) for w, t in run.first_seen.items()}
    assert times == sorted(times), when
    assert times[-1] - run.started < BOUND_S, when
    # the give-up log ran once, although the failure stays and the fallback timer ticked
    # at 10 Hz for 1.5 s more; the restart recovered flaky once
    assert run.counts[STEPS[4][3]] == 1, run.counts
    assert run.counts[STEPS[1][3]] == 1, run.counts
