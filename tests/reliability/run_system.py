"""Run a system file through the Launcher API, like ``sugar run``, for the fault tests.

``python -m tests.reliability.run_system FILE [--mode M] [--trace F] [--ready F]``:
validates FILE (exit 1 when invalid), builds its launcher (``sugarcoat.system.build``),
writes ``{"pid", "components": {name: pid}}`` to the ``--ready`` file once every
component is ACTIVE, prints ``[status] name: state, health, restarts N`` on each change,
and blocks in ``Launcher.bringup()`` until SIGINT/SIGTERM. Exit code: the LaunchResult's.

(Same path as ``sugar run`` — validate → build_launcher → bringup — without the display;
it also works while the CLI and the launcher disagree on ``bringup()``'s options.)
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("--mode", choices=("threads", "processes"))
    ap.add_argument("--trace")
    ap.add_argument("--ready")
    args = ap.parse_args(argv)

    from sugarcoat.errors import SugarcoatError
    from sugarcoat.system.build import build_launcher
    from sugarcoat.system.diagnostics import has_errors, render_text
    from sugarcoat.system.validate import validate_file

    result = validate_file(args.file)
    if has_errors(result.diagnostics):
        print(render_text(result.diagnostics), file=sys.stderr)
        return 1
    built = build_launcher(result.model, mode=args.mode, trace_file=args.trace)
    launcher = built.launcher
    ready = Path(args.ready) if args.ready else None

    def watch() -> None:
        last: dict[str, tuple[object, ...]] = {}
        announced = False
        while True:
            try:
                status = launcher.status()
            except Exception:  # not started yet
                status = {}
            for name, info in status.items():
                row = (info.lifecycle_state, info.health, info.restarts, info.pid)
                if last.get(name) != row:
                    last[name] = row
                    print(f"[status] {name}: {info.lifecycle_state}, {info.health}, "
                          f"restarts {info.restarts}, pid {info.pid}", flush=True)
            if (ready and not announced and status
                    and all(s.lifecycle_state == "active" for s in status.values())):
                tmp = ready.with_suffix(".tmp")
                tmp.write_text(json.dumps({"pid": os.getpid(),
                                           "components": {n: s.pid for n, s in status.items()}}))
                tmp.rename(ready)
                announced = True
            time.sleep(0.05)

    threading.Thread(target=watch, daemon=True).start()
    try:
        res = launcher.bringup()
    except SugarcoatError as exc:
        print(f"bring-up failed: {exc}", file=sys.stderr, flush=True)
        return 1
    if res.gave_up:
        print(f"gave up: {', '.join(res.gave_up)}", flush=True)
    print(f"stopped ({res.reason}) exit {res.exit_code}", flush=True)
    return res.exit_code


if __name__ == "__main__":
    sys.exit(main())
