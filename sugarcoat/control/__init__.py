"""The control plane: operate a running system from any process (docs/control-plane.md).

* :mod:`sugarcoat.control.names` — the ``/_sugar/<system>/`` namespace and the bounds;
* :mod:`sugarcoat.control.server` — served by every Launcher (state, firings, commands);
* :mod:`sugarcoat.control.commands` — the verbs, run against a Launcher;
* :mod:`sugarcoat.control.forwarder` — component processes publish their hosted firings;
* :mod:`sugarcoat.control.client` — what the ``sugar`` verbs (and a dashboard) use;
* :mod:`sugarcoat.control.lock` — one launcher per system part and ROS domain.

Importing this package does not import rclpy.
"""

__all__: list[str] = []
