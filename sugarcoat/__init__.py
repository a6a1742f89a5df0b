"""Sugarcoat: declarative orchestration of event-driven ROS 2 systems.

Importing ``sugarcoat`` (or ``sugarcoat.system``) never imports rclpy; the runtime
modules (``sugarcoat.core``, ``sugarcoat.launch``) do.
"""

from sugarcoat.errors import SugarcoatError

__all__ = ["SugarcoatError", "__version__"]
__version__ = "0.1.0"
