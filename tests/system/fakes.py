"""Light stand-ins for component classes (no rclpy), injected through Registry(components=...).

They mirror the demo components' configs and actions so the table-driven cases do not
depend on the demo package.
"""

from __future__ import annotations

from typing import Any

from attrs import define, field

from sugarcoat.config import BaseComponentConfig
from sugarcoat.config.validators import in_range
from sugarcoat.core.ports import AllowedTopics
from sugarcoat.utils import component_action, component_fallback, get_action_spec

__all__ = ["FAKE_COMPONENTS", "fake_registry"]


class _Fake:
    """Collects decorated methods like BaseComponent.get_actions does."""

    @classmethod
    def get_actions(cls) -> dict[str, Any]:
        out = {}
        for name in dir(cls):
            spec = get_action_spec(getattr(cls, name))
            if spec is not None:
                out[name] = spec
        return out


@define(kw_only=True)
class BatteryConfig(BaseComponentConfig):
    initial_level: float = 100.0
    drain_per_second: float = 1.0
    min_level: float = 0.0


class Battery(_Fake):
    allowed_outputs = [AllowedTopics("level", ["Float32"], number_required=0, number_optional=8)]

    def __init__(self, component_name: str, config: BatteryConfig | None = None) -> None:
        self.config = config

    @component_action(description={"type": "function", "function": {
        "name": "recharge", "description": "Refill the battery."}})
    def recharge(self, level: float = 100.0) -> bool:
        return True

    @component_action
    def set_drain(self, rate: float) -> bool:
        return True


@define(kw_only=True)
class DriverConfig(BaseComponentConfig):
    speed: float = field(default=0.5, validator=in_range(0.0, 2.0))
    turn_rate: float = 0.0


class Driver(_Fake):
    def __init__(self, component_name: str, config: DriverConfig | None = None) -> None:
        self.config = config

    @component_action
    def halt(self) -> bool:
        return True

    @component_action
    def resume(self) -> bool:
        return True

    @component_action
    def set_speed(self, speed: float) -> bool:
        return True


@define(kw_only=True)
class OdometryConfig(BaseComponentConfig):
    start_x: float = 0.0
    start_y: float = 0.0


class Odometry(_Fake):
    def __init__(self, component_name: str, config: OdometryConfig | None = None) -> None:
        self.config = config

    @component_action
    def reset_pose(self) -> bool:
        return True


@define(kw_only=True)
class WatcherConfig(BaseComponentConfig):
    threshold: float = 20.0
    above: bool = False


class Watcher(_Fake):
    def __init__(self, component_name: str, config: WatcherConfig | None = None) -> None:
        self.config = config

    @component_action
    def set_threshold(self, value: float) -> bool:
        return True


@define(kw_only=True)
class FlakyConfig(BaseComponentConfig):
    fail_after: float = 0.0
    raise_in_step: bool = False
    crash_after: float = 0.0
    hang_after: float = 0.0
    fix_works: bool = True
    wear_out: int = 0


class Flaky(_Fake):
    def __init__(self, component_name: str, config: FlakyConfig | None = None) -> None:
        self.config = config

    @component_fallback
    def fix(self) -> bool:
        return True

    @component_action
    def fail_now(self) -> bool:
        return True


FAKE_COMPONENTS: dict[str, type] = {
    "demo.battery": Battery,
    "demo.driver": Driver,
    "demo.odometry": Odometry,
    "demo.watcher": Watcher,
    "demo.flaky": Flaky,
}


def fake_registry() -> Any:
    """A Registry over the fakes only (no entry points, no rclpy)."""
    from sugarcoat.system.registry import Registry

    return Registry(components=FAKE_COMPONENTS, entry_points=False)
