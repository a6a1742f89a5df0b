"""Demo components used by the example systems (registered as ``sugarcoat.components``
entry points: ``demo.battery``, ``demo.driver``, ``demo.odometry``, ``demo.watcher``,
``demo.flaky``, ``demo.camera``, ``demo.brightness``). Import the modules directly; this
package imports nothing."""

__all__: list[str] = []
