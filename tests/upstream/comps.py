"""Components the upstream-parity tests run in processes mode (importable: tests.upstream)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from attrs import define, field

from sugarcoat.config import BaseComponentConfig
from sugarcoat.core import BaseComponent
from sugarcoat.utils import component_action


@define(kw_only=True)
class MarkConfig(BaseComponentConfig):
    mark: str = field(default="")


class BrokenUntilFixed(BaseComponent):
    """Its step raises until ``fix(note)`` ran; ``fix`` writes ``note pid`` to ``mark``."""

    def __init__(self, component_name: str, config: MarkConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, config=config, **kwargs)
        self.fixed = False

    @component_action
    def fix(self, note: str, times: int = 1) -> bool:
        self.fixed = True
        mark = Path(self.config.mark)  # written whole (rename): a reader polls exists()
        tmp = mark.with_name(mark.name + ".tmp")
        tmp.write_text(f"{note} {times} {os.getpid()}")
        tmp.replace(mark)
        return True

    def _execution_step(self) -> None:
        if not self.fixed:
            raise RuntimeError("broken until fixed")


class Talker(BaseComponent):
    """Publishes ``config.mark`` on its one output at loop_rate."""

    def __init__(self, component_name: str, config: MarkConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, config=config, **kwargs)

    def _execution_step(self) -> None:
        self.publishers_dict[self.outputs[0].name].publish(self.config.mark)


def shout(data: str) -> str:
    """A publisher preprocessor (module-level: usable in processes mode)."""
    return data.upper() + "!"


@define(kw_only=True)
class FailsConfig(BaseComponentConfig):
    fail_configure: int = field(default=0)  # the first N configures raise
    fail_activate: int = field(default=0)  # the first N activates raise


class FailsFirst(BaseComponent):
    """``configure``/``activate`` raise the first ``fail_*`` times (counted in-process)."""

    def __init__(self, component_name: str, config: FailsConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, config=config, **kwargs)
        self.tries = {"configure": 0, "activate": 0}

    def _attempt(self, hook: str) -> None:
        self.tries[hook] += 1
        if self.tries[hook] <= getattr(self.config, f"fail_{hook}"):
            raise RuntimeError(f"{hook} attempt {self.tries[hook]} fails")

    def custom_on_configure(self) -> None:
        self._attempt("configure")

    def custom_on_activate(self) -> None:
        self._attempt("activate")
