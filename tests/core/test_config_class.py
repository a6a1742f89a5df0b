"""BaseComponent.config_class: the nearest ``config`` annotation up the MRO (pure: no ROS)."""

from __future__ import annotations

from typing import Any

from sugarcoat.config import BaseComponentConfig
from sugarcoat.core.component import BaseComponent
from sugarcoat.demo.flaky import FlakyComponent, FlakyConfig
from sugarcoat.system.registry import config_class_of


class _PassThrough(FlakyComponent):
    """Overrides __init__ without naming config: the parent's config class applies."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)


class _Unannotated(BaseComponent):
    def __init__(self, component_name: str, config=None, **kwargs: Any) -> None:  # noqa: ANN001
        super().__init__(component_name, config=config, **kwargs)


def test_a_subclass_without_annotation_inherits_its_parents_config_class() -> None:
    assert _PassThrough.config_class() is FlakyConfig
    assert config_class_of(_PassThrough) is FlakyConfig


def test_no_annotation_anywhere_is_the_base_config_class() -> None:
    assert _Unannotated.config_class() is BaseComponentConfig
    assert FlakyComponent.config_class() is FlakyConfig
