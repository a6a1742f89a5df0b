"""The built-in SupportedTypes, one module per ROS package (importing registers them)."""

from sugarcoat.io.types import geometry, nav, sensor, std, sugarcoat_types

__all__ = ["geometry", "nav", "sensor", "std", "sugarcoat_types"]
