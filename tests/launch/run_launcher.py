"""A launcher as a separate process, for the signal tests.

``python tests/launch/run_launcher.py MODE READY_FILE [JSON_OPTIONS]``: brings up three
TestNodes (``l_a``, ``l_b`` depending on ``l_a``, ``l_c``) in ``threads`` or
``processes`` mode, writes ``{"pid", "components": {name: pid}}`` to READY_FILE once all
are ACTIVE, and blocks in ``bringup()``. Exit code: the LaunchResult's, or 1 with the
error on stderr when bring-up fails (like ``sugar run``).
"""

from __future__ import annotations

import json
import os
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from sugarcoat.errors import LaunchError  # noqa: E402
from sugarcoat.launch.description import ComponentSpec  # noqa: E402
from sugarcoat.launch.launcher import Launcher  # noqa: E402

TEST_NODE = "tests.launch.components:TestNode"


def main() -> int:
    import faulthandler
    import signal

    faulthandler.register(signal.SIGUSR1, all_threads=True)
    faulthandler.enable(all_threads=True)  # a crash (SIGSEGV...) prints every thread's stack
    import logging

    logging.basicConfig(level=logging.INFO, format="%(relativeCreated)d %(name)s %(message)s")
    mode, ready = sys.argv[1], Path(sys.argv[2])
    opts = json.loads(sys.argv[3]) if len(sys.argv) > 3 else {}
    la = Launcher(activation_timeout=float(opts.get("activation_timeout", 15.0)),
                  shutdown_grace=float(opts.get("shutdown_grace", 5.0)))
    cfg = opts.get("config", {})
    la.add_pkg(
        [ComponentSpec(n, TEST_NODE, config=dict(cfg.get(n, {}))) for n in ("l_a", "l_b", "l_c")],
        multiprocessing=(mode == "processes"),
        depends_on={"l_b": ["l_a"]},
    )

    def announce() -> None:
        while True:
            try:
                status = la.status()
            except Exception:  # not started yet
                status = {}
            if status and all(s.lifecycle_state == "active" for s in status.values()):
                tmp = ready.with_suffix(".tmp")
                tmp.write_text(json.dumps(
                    {"pid": os.getpid(), "components": {n: s.pid for n, s in status.items()}}))
                tmp.rename(ready)
                return
            time.sleep(0.02)

    threading.Thread(target=announce, daemon=True).start()
    try:
        result = la.bringup()
    except LaunchError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(json.dumps({"reason": result.reason, "unclean": result.unclean}), flush=True)
    return result.exit_code


if __name__ == "__main__":
    sys.exit(main())
