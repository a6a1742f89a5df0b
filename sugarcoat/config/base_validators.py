"""Upstream's module name for the field validators (``from ros_sugar.config import
base_validators``): the validators of :mod:`sugarcoat.config.validators`, re-exported."""

from __future__ import annotations

from .validators import (
    array_shape,
    ge,
    gt,
    in_,
    in_range,
    in_range_discretized,
    le,
    list_contained_in,
    lt,
)

__all__ = ["array_shape", "ge", "gt", "in_", "in_range", "in_range_discretized", "le",
           "list_contained_in", "lt"]
