"""Upstream Launcher methods a ported recipe calls: on_process_fail, fallback_rate,
configure, add_pkg's package_name / executable_entry_point, bringup's arguments."""

from __future__ import annotations

import inspect

import pytest

from sugarcoat.config import BaseComponentConfig
from sugarcoat.core import BaseComponent
from sugarcoat.errors import LaunchError
from sugarcoat.launch import Launcher
from sugarcoat.launch.description import ComponentSpec
from sugarcoat.launch.policy import RestartTracker
from sugarcoat.limits import LimitError


def test_on_process_fail_sets_a_lifetime_budget() -> None:
    la = Launcher()
    la.on_process_fail(max_retries=2)
    assert la.restart_policy.policy == "on-failure" and la.restart_policy.max_restarts == 2
    tracker = RestartTracker(la.restart_policy)
    # upstream counts retries over the whole run: a day apart still spends the budget
    assert tracker.next_restart(1, now=0.0) is not None
    assert tracker.next_restart(1, now=86_400.0) is not None
    assert tracker.next_restart(1, now=2 * 86_400.0) is None and tracker.gave_up
    for bad in (0, -1, 1.5, True, "3"):
        with pytest.raises(LaunchError, match="max_retries"):
            la.on_process_fail(max_retries=bad)


def test_fallback_rate_property_and_configure() -> None:
    live = BaseComponent("api_live", config=BaseComponentConfig(fallback_rate=5.0))
    spec = ComponentSpec(name="api_spec", component_type="demo.battery",
                         config={"fallback_rate": 2.0})
    la = Launcher()
    la.add_pkg([live, spec], package_name="automatika_ros_sugar",
               executable_entry_point="executable")
    assert la.fallback_rate == {"api_live": 5.0, "api_spec": 2.0}
    la.fallback_rate = 20.0
    assert la.fallback_rate == {"api_live": 20.0, "api_spec": 20.0}
    with pytest.raises(LimitError):
        la.fallback_rate = 1e6
    la.configure("/tmp/params.yaml", component_name="api_live")
    assert live.config_file == "/tmp/params.yaml" and spec.config_file is None
    la.configure("/tmp/all.yaml")
    assert spec.config_file == "/tmp/all.yaml"
    with pytest.raises(LaunchError, match="no component named 'nope'"):
        la.configure("/tmp/x.yaml", component_name="nope")


def test_add_pkg_package_arguments_are_checked() -> None:
    with pytest.raises(LaunchError, match="package_name"):
        Launcher().add_pkg([BaseComponent("api_bad")], package_name=3)


def test_bringup_takes_upstream_arguments() -> None:
    params = inspect.signature(Launcher.bringup).parameters
    assert list(params)[1:4] == ["config_file", "introspect", "launch_debug"]
    assert params["duration"].kind is inspect.Parameter.KEYWORD_ONLY
    assert Launcher(activation_timeout=None).activation_timeout > 0  # upstream's default


def test_run_type_reads_upstream_names() -> None:
    from sugarcoat.core.run_types import ComponentRunType

    assert ComponentRunType.from_value("ActionServer") is ComponentRunType.ACTION_SERVER
    assert ComponentRunType.from_value("Timed") is ComponentRunType.TIMED
    comp = BaseComponent("api_run_type", run_type="Server")
    assert comp.run_type is ComponentRunType.SERVER
    comp.run_type = "ActionServer"  # upstream recipes assign it
    assert comp.run_type is ComponentRunType.ACTION_SERVER
    with pytest.raises(Exception, match="unknown run type"):
        comp.run_type = "Sometimes"


def test_node_name_and_top_level_launcher() -> None:
    import sugarcoat

    comp = BaseComponent("api_node_name")
    assert comp.node_name == "api_node_name" and not comp.has_ros_node
    assert sugarcoat.Launcher is Launcher  # upstream: from ros_sugar import Launcher


def test_upstream_config_recipe_imports() -> None:
    from attrs import define, field

    from sugarcoat.config import BaseComponentConfig, base_validators

    @define(kw_only=True)
    class AwesomeConfig(BaseComponentConfig):  # upstream's "create your package" example
        extra_float: float = field(
            default=10.0, validator=base_validators.in_range(min_value=1e-9, max_value=1e9))
        extra_flag: bool = field(default=True)

    assert AwesomeConfig().extra_float == 10.0
    with pytest.raises(Exception, match="extra_float"):
        AwesomeConfig(extra_float=0.0)
