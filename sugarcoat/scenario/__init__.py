"""Scenarios: prove what a system file's events do (``sugar test``).

A scenario file (``*.scenario.yaml``) names a system file, timed steps and expectations
(docs/scenarios.md). Offline runs use the system's own event engine and action routing on
a virtual clock (:mod:`sugarcoat.scenario.offline`); ``--live`` runs bring the system up
and check the trace (:mod:`sugarcoat.scenario.live`). ``import sugarcoat.scenario`` does not
import rclpy.
"""

from __future__ import annotations

from sugarcoat.scenario.load import LoadedScenario, load_scenario
from sugarcoat.scenario.model import Expectation, Scenario, ScenarioError, Step
from sugarcoat.scenario.runner import ScenarioResult, run_loaded, run_scenario

__all__ = [
    "Expectation",
    "LoadedScenario",
    "Scenario",
    "ScenarioError",
    "ScenarioResult",
    "Step",
    "load_scenario",
    "run_loaded",
    "run_scenario",
]
