# Fallbacks whose actions reach components over ROS services (tests/launch/test_fallback_targets.py).
#
# `driver` gives up at once (max_retries: 0) and its on_giveup runs every action that targets
# ANOTHER component, one after the other (each one "done" runs the next): the drain is set
# to 0, the level to 42 (a method of battery), battery is stopped, started, restarted, and
# set_params. `selfheal` restarts ITSELF with a system action (over its own lifecycle
# services), which recovers it (its fault comes back after each activation).
version: 1
name: fbtargets
topics:
  level: {name: /fbt_level, type: Float32}
components:
  battery:
    type: demo.battery
    outputs: [level]
    config: {drain_per_second: 1.5}
  driver:
    type: demo.flaky
    depends_on: [battery]  # its fallbacks set battery's parameters: declared once configured
    config: {fail_after: 0.3, fix_works: false, fallback_rate: 10.0}
    fallbacks:
      on_component_fail: {do: fix, max_retries: 0}
      on_giveup:
        max_retries: 3  # a reply DDS loses under load fails one attempt, not the chain
        do:
          - {action: set_param, component: battery, name: drain_per_second, value: 0.0}
          - {action: battery.recharge, args: {level: 42.0}}
          - {action: stop, component: battery}
          - {action: start, component: battery}
          - {action: restart, component: battery}
          - {action: set_params, component: battery, params: {min_level: 5.0}}
          - {action: log, msg: "driver: every targeted fallback action ran"}
  selfheal:
    type: demo.flaky
    config: {fail_after: 1.0, fallback_rate: 10.0}
    fallbacks:
      on_component_fail:
        do: {action: restart, component: selfheal}
        max_retries: 3
