"""The declarative layer never starts ROS: no rclpy at import, no init, no node.

Checked in fresh subprocesses, since the test session itself may have imported rclpy.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _run(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=120, check=False)


def test_importing_sugarcoat_system_does_not_import_rclpy() -> None:
    proc = _run(
        "import sys\n"
        "import sugarcoat.system\n"
        "from sugarcoat.system import (conditions, diagnostics, graph, load, model, registry,"
        " schema, validate, checks, fill, typecheck, fastschema, tomlpos, args, substitute,"
        " expand, qualify, expanded)\n"
        "import sugarcoat.cli.app, sugarcoat.cli.validate, sugarcoat.cli.graph\n"
        "import sugarcoat.cli.config\n"
        "from tests.system.fakes import fake_registry\n"
        "r = validate.validate_file('examples/systems/battery_patrol.yaml', fake_registry())\n"
        "assert r.model is not None\n"
        "r = validate.validate_file('examples/systems/two_batteries.yaml', fake_registry(),"
        " args={'rear_start': '40'})\n"
        "assert r.model is not None\n"
        "expanded.dump(expanded.expanded_data(r.expansion.doc.data, '.'), 'toml')\n"
        "graph.to_dot(r.model)\n"
        "print('rclpy' in sys.modules)\n")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "False"


def test_validate_with_real_components_never_inits_ros() -> None:
    proc = _run(
        "import rclpy\n"
        "def boom(*a, **k):\n"
        "    raise SystemExit('rclpy.init called')\n"
        "rclpy.init = boom\n"
        "import rclpy.node, rclpy.lifecycle\n"
        "rclpy.node.Node.__init__ = boom\n"
        "from sugarcoat.system.validate import validate_file\n"
        "from sugarcoat.system.graph import to_dot\n"
        "import glob\n"
        "for f in sorted(glob.glob('examples/systems/*.*')):\n"
        "    r = validate_file(f)\n"
        "    assert r.model is not None, f\n"
        "    to_dot(r.model)\n"
        "print('ok', rclpy.ok())\n")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.strip() == "ok False"
