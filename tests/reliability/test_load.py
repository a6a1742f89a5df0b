"""Load, short form (the 60 s figures come from ``python -m tests.reliability.load``):
20 topics × 100 Hz into one Monitor with 200 events; every on-any event fires exactly once
per message (published vs traced, per event) and memory does not run away."""

from __future__ import annotations

import pytest

from tests.reliability.load import run_load

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(90),
              pytest.mark.xdist_group("rel-load")]


def test_no_firing_missed_under_load(tmp_path) -> None:
    fig = run_load(duration=8.0, topics=20, rate=100.0, events=200, on_any_per_topic=1,
                   workdir=tmp_path, drain_timeout=15.0)
    assert fig["published"] >= 20 * 100 * 8 * 0.95, fig
    assert fig["firings_expected"] == fig["published"]
    assert fig["missed"] == 0 and fig["duplicated"] == 0, fig
    assert fig["firings_recorded"] == fig["firings_expected"], fig
    assert fig["field_events_fired"] == 0, fig
    assert fig["exit_code"] == 0, fig
    # bounded memory: a leak of one small object per firing (16,000 here) would show
    assert fig["rss_kb_end"] - fig["rss_kb_start"] < 20_000, fig
