"""Component and action resolution: entry points, import paths, clashes, introspection."""

from __future__ import annotations

import pytest

from sugarcoat.config import BaseComponentConfig
from sugarcoat.errors import ComponentError
from sugarcoat.system import registry as reg
from sugarcoat.system.registry import Registry, config_class_of
from tests.system import fakes


def test_injected_components_config_classes_and_actions() -> None:
    r = fakes.fake_registry()
    info = r.component("demo.driver")
    assert info.cls is fakes.Driver and info.config_class is fakes.DriverConfig
    assert info.actions["set_speed"].required == ["speed"]
    assert info.actions["halt"].kind == "action" and info.actions["restart"].kind == "builtin"
    battery = r.component("demo.battery")
    assert battery.actions["recharge"].description == "Refill the battery."
    assert battery.actions["recharge"].params[0].default == 100.0
    assert r.component("demo.flaky").actions["fix"].kind == "fallback"
    assert r.component("demo.driver") is info  # cached


def test_unknown_type_has_a_hint_and_is_cached() -> None:
    r = fakes.fake_registry()
    with pytest.raises(ComponentError, match="unknown component type") as info:
        r.component("demo.drivr")
    assert info.value.hint == "did you mean 'demo.driver'?"


def test_import_paths() -> None:
    r = Registry(entry_points=False)
    from sugarcoat.demo.watcher import ThresholdWatcher, WatcherConfig

    info = r.component("sugarcoat.demo.watcher:ThresholdWatcher")
    assert info.cls is ThresholdWatcher and info.config_class is WatcherConfig
    with pytest.raises(ComponentError, match="cannot import module"):
        r.component("tests.system.nope:X")
    with pytest.raises(ComponentError, match="has no attribute"):
        r.component("tests.system.fakes:Nope")
    with pytest.raises(ComponentError, match="not a class"):
        r.component("tests.system.fakes:FAKE_COMPONENTS")
    with pytest.raises(ComponentError, match="not a BaseComponent subclass"):
        r.component("tests.system.fakes:Driver")


def test_entry_points_resolve_to_base_components() -> None:
    from sugarcoat.core.component import BaseComponent

    r = Registry()
    assert {"demo.battery", "demo.driver", "demo.odometry", "demo.watcher",
            "demo.flaky"} <= set(r.component_names())
    info = r.component("demo.watcher")
    assert issubclass(info.cls, BaseComponent)
    assert "set_threshold" in info.actions and "threshold" in {
        f.name for f in info.config_class.fields_info()}


def test_a_name_offered_by_two_distributions_is_an_error(
        monkeypatch: pytest.MonkeyPatch) -> None:
    fake = {"x.dup": [("dist-a", "a.mod:C"), ("dist-b", "b.mod:C")]}
    from sugarcoat.protocol import component_types

    monkeypatch.setattr(component_types, "entry_points_of",
                        lambda group: fake if group == reg.COMPONENT_GROUP else
                        {"act": [("dist-a", "a:f"), ("dist-c", "c:f")]})
    r = Registry()
    with pytest.raises(ComponentError, match="dist-a, dist-b"):
        r.component("x.dup")
    with pytest.raises(ComponentError, match="dist-a, dist-c"):
        r.plugin_action("act")


def test_config_class_fallbacks() -> None:
    class NoAnnotation:
        def __init__(self, component_name: str, config=None) -> None:  # noqa: ANN001
            pass

    class Explicit:
        @classmethod
        def config_class(cls) -> type:
            return fakes.BatteryConfig

    assert config_class_of(NoAnnotation) is BaseComponentConfig
    assert config_class_of(Explicit) is fakes.BatteryConfig
    assert config_class_of(fakes.Odometry) is fakes.OdometryConfig


class _NoAnnotation(fakes._Fake):
    """A component whose __init__ forgot the config annotation."""

    def __init__(self, component_name: str, config=None) -> None:  # noqa: ANN001
        self.config = config


def test_unknown_config_keys_of_a_class_without_config_annotation_say_why(tmp_path) -> None:
    from sugarcoat.system.validate import validate_file

    path = tmp_path / "s.yaml"
    path.write_text("version: 1\nname: s\ncomponents:\n"
                    "  m: {type: my.thing, config: {speed: 2.0, loop_rate: 5.0}}\n")
    registry = Registry(components={**fakes.FAKE_COMPONENTS, "my.thing": _NoAnnotation},
                        entry_points=False)
    result = validate_file(path, registry)
    [err] = result.errors
    assert err.message == "unknown key 'speed'" and err.path == "components.m.config.speed"
    assert "config class is BaseComponentConfig, the base one" in (err.hint or "")
    assert "_NoAnnotation.__init__" in err.hint
    assert "config: MyConfig | None = None" in err.hint
    # a class that has its own config class gets no such hint
    path.write_text("version: 1\nname: s\ncomponents:\n"
                    "  b: {type: demo.battery, config: {speeed: 2.0}}\n")
    [err] = validate_file(path, registry).errors
    assert "base one" not in (err.hint or "")
