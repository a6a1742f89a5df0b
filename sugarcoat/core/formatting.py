"""How values print: short floats and the format spec of live values in text (pure).

* :func:`short_value` — a float that is exactly a float32 (a ``Float32`` field) prints as
  the float32 would: ``0.44254804``, not ``0.4425480365753174``;
* :func:`split_format_spec` — ``"distance.data:.2f"`` → ``("distance.data", ".2f")``: a
  live value inside text may carry a Python format spec (the mini-language only, width
  and precision at most 3 digits; nothing is evaluated);
* :func:`format_value` — the text of a value under such a spec (or short, without one).
"""

from __future__ import annotations

import math
import re
import struct
from typing import Any

__all__ = ["short_value", "split_format_spec", "format_value", "FORMAT_SPEC"]

#: the accepted format specs: ``[[fill]align][sign][z][#][0][width][grouping][.prec][type]``
FORMAT_SPEC = re.compile(
    r"^(?:[^{}]?[<>=^])?[+\- ]?z?#?0?\d{0,3}[,_]?(?:\.\d{1,3})?[bcdeEfFgGnosxX%]?$")


def _f32(value: float) -> float:
    try:
        import numpy

        return float(str(numpy.float32(value)))
    except (ImportError, ValueError):  # pragma: no cover - numpy comes with rclpy
        return float(f"{value:.9g}")


def short_value(value: Any) -> Any:
    """``value`` (and the floats inside dicts and lists) with float32s at their short form."""
    if isinstance(value, float):
        if not math.isfinite(value):
            return value
        try:
            as32 = struct.unpack("f", struct.pack("f", value))[0]
        except OverflowError:
            return value
        return _f32(value) if as32 == value else value
    if isinstance(value, dict):
        return {k: short_value(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [short_value(v) for v in value]
    return value


def split_format_spec(ref: str) -> tuple[str, str | None]:
    """``"topic.field:spec"`` → ``("topic.field", "spec")``; no ``:`` → ``(ref, None)``."""
    body, sep, spec = ref.partition(":")
    return (body.strip(), spec.strip()) if sep else (ref.strip(), None)


def format_value(value: Any, spec: str | None) -> str:
    """``format(value, spec)``; a value the spec does not fit prints as without it."""
    if spec:
        try:
            return format(value, spec)
        except (TypeError, ValueError):
            pass
    short = short_value(value)
    return str(short)
