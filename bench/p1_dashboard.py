"""P1 (bench/p1_event_latency.py) with the web dashboard open on the benchmark's system.

``--where process`` (default): ``sugar ui`` in another process, as a second terminal runs it;
``--where inprocess``: the dashboard inside the benchmark's process, as ``sugar run --ui``
serves it, and sampling the benchmark's two topics (100 Hz each). Either way a headless
Chromium page (``/usr/bin/chromium``) is connected to it, receiving every firing live.
``--where none`` runs P1 alone, for a comparison in the same conditions.

    python -m bench.p1_dashboard [--where process|inprocess|none] [--quick]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

__all__ = ["main"]

_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--where", choices=("process", "inprocess", "none"), default="process")
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)

    import bench.p1_event_latency as p1
    from bench.common import isolate_ros

    keep: list[Any] = []

    def isolate_and_open() -> int:
        domain = isolate_ros()
        if args.where == "none":
            return domain
        if args.where == "process":
            sugar = str(Path(sys.executable).with_name("sugar"))
            log = open(os.devnull, "wb")  # noqa: SIM115 - for the process' life
            proc = subprocess.Popen([sugar, "ui", "--bind", "127.0.0.1:18799"],  # noqa: S603
                                    stdout=log, stderr=log)
            keep.append(proc)
            url = "http://127.0.0.1:18799/"
        else:
            from sugarcoat.ui.server import Dashboard

            dash = Dashboard("127.0.0.1", 0, None, ["p1"]).start()
            dash.hub.sampler.follow("p1", "/p1/component", "Float64")
            dash.hub.sampler.follow("p1", "/p1/monitor", "Float64")
            keep.append(dash)
            url = dash.url
        from playwright.sync_api import sync_playwright

        pw = sync_playwright().start()
        browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=_ARGS)
        page = browser.new_page()
        for _ in range(100):
            try:
                page.goto(url)
                break
            except Exception:  # noqa: BLE001 - not listening yet
                time.sleep(0.2)
        page.locator("#conn.on").wait_for(timeout=20000)
        keep.extend([pw, browser, page])
        return domain

    p1.isolate_ros = isolate_and_open
    try:
        code = p1.main(["--no-save"] + (["--quick"] if args.quick else []))
        if len(keep) > 1:
            page = keep[-1]
            shown = page.locator("#events li.firing").count()
            print(f"firings shown on the page at the end: {shown}")
        return code
    finally:
        for thing in reversed(keep):
            for name in ("close", "stop", "terminate"):
                fn = getattr(thing, name, None)
                if fn is not None:
                    try:
                        fn()
                    except Exception:  # noqa: BLE001, S110 - tearing down
                        pass
                    break


if __name__ == "__main__":
    raise SystemExit(main())
