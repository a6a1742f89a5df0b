"""docs/components.md is followed, literally: its code blocks with a ``title="PATH"`` make
a package, which is built and installed with pip (into a directory of its own, offline),
found through its ``sugarcoat.components`` entry point, and the page's system file runs
with ``sugar run``: the thermostat publishes, its action and its fallback run.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.examples.observe import SUGAR, run_and_observe

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "components.md"
_BLOCK = re.compile(r'^```(\w+) title="([^"]+)"\n(.*?)^```$', re.S | re.M)


def page_files() -> dict[str, str]:
    """``{relative path: text}`` of the page's titled code blocks."""
    return {m.group(2): m.group(3) for m in _BLOCK.finditer(PAGE.read_text(encoding="utf-8"))}


def test_the_page_has_the_whole_package() -> None:
    files = page_files()
    assert set(files) == {"pyproject.toml", "greenhouse.yaml", "src/greenhouse/__init__.py",
                          "src/greenhouse/thermostat.py"}
    assert '[project.entry-points."sugarcoat.components"]' in files["pyproject.toml"]
    assert "config: ThermostatConfig | None = None" in files["src/greenhouse/thermostat.py"]


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The page's package written out and pip-installed into ``site/``; (project, site)."""
    base = tmp_path_factory.mktemp("guide")
    project, site = base / "greenhouse", base / "site"
    for rel, text in page_files().items():
        path = project / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "--no-build-isolation",
         "--no-index", "--quiet", "--target", str(site), str(project)],
        capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert list(site.glob("greenhouse-*.dist-info/entry_points.txt"))
    return project, site


def _env(site: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(site), env.get("PYTHONPATH")]))
    return env


def test_the_installed_component_is_found_and_the_system_file_validates(installed) -> None:
    project, site = installed
    proc = subprocess.run([SUGAR, "components", "greenhouse.thermostat", "--format", "json"],
                          capture_output=True, text=True, env=_env(site), timeout=120,
                          check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "greenhouse.thermostat:Thermostat" in proc.stdout
    assert '"config_class": "ThermostatConfig"' in proc.stdout
    assert '"set_target"' in proc.stdout and '"recalibrate"' in proc.stdout
    proc = subprocess.run([SUGAR, "validate", "greenhouse.yaml"], cwd=project,
                          capture_output=True, text=True, env=_env(site), timeout=120,
                          check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.ros
def test_the_pages_system_file_runs(installed, monkeypatch: pytest.MonkeyPatch) -> None:
    """What the page says you see: heat on, then too_cold sets the target (the component
    action), the jump is a glitch and recalibrate (the fallback) heals it, heat off."""
    project, site = installed
    monkeypatch.setenv("PYTHONPATH", _env(site)["PYTHONPATH"])
    log, string = "rcl_interfaces/msg/Log", "std_msgs/msg/String"
    run = run_and_observe(
        [str(project / "greenhouse.yaml"), "--no-live", "--duration", "40"], [
            ("/heater", string, lambda m: m.data.startswith("heat on at 2"),
             "the thermostat switched the heater on"),
            ("/rosout", log, lambda m: m.name == "thermostat"
             and m.msg == "thermostat: target 22", "too_cold called thermostat.set_target"),
            ("/rosout", log, lambda m: m.name == "thermostat"
             and m.msg == "thermostat: recalibrated", "the recalibrate fallback ran"),
            ("/rosout", log, lambda m: m.name == "thermostat"
             and m.msg == "fallback on_component_fail[0] recovered the component",
             "the fallback healed the component"),
        ], timeout=40.0)
    assert run.observed, run.why()
    assert run.returncode == 0, run.output[-3000:]
    assert "Traceback" not in run.output
