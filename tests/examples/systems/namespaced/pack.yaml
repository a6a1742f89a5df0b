# One pack (a battery and a flaky component), included twice by packs.yaml.
version: 1
name: pack
topics:
  level: {name: battery_level, type: Float32}
  count: {name: flaky_count, type: Float32}
components:
  battery:
    type: demo.battery
    outputs: [level]
    config: {loop_rate: 20.0, initial_level: 40.0, drain_per_second: 15.0}
  flaky:
    type: demo.flaky
    outputs: [count]
    config: {loop_rate: 10.0, fail_after: 0.5}
    fallbacks:
      on_component_fail: {do: fix}
