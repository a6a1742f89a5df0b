"""Sugarcoat: declarative orchestration of event-driven ROS 2 systems.

Importing ``sugarcoat`` (or ``sugarcoat.system``) never imports rclpy; the runtime
modules (``sugarcoat.core``, ``sugarcoat.launch``) do, and so does ``sugarcoat.Launcher``
(upstream's ``from ros_sugar import Launcher``) when first used.
"""

from sugarcoat._lazy import lazy_exports
from sugarcoat.errors import SugarcoatError

# upstream recipes write ``from ros_sugar import Launcher``: resolved on use (no rclpy before)
_EXPORTS: dict[str, str] = {"Launcher": "sugarcoat.launch.launcher"}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())

__all__ = ["Launcher", "SugarcoatError", "__version__"]
__version__ = "0.1.0"
