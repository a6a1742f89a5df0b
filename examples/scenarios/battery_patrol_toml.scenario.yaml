# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The TOML spelling of battery_patrol behaves the same.
system: ../systems/battery_patrol.toml
steps:
  - {at: 0.0, publish: {topic: battery, msg: {data: 12.5}}}
expect:
  - {event: low_battery, times: 1}
  - {action: driver.halt, times: 1}
  - {log: "battery at 12.5"}
live:   # sugar test --live: the scenario plays the battery, so the real one stays silent
  config: {battery: {loop_rate: 0.001}}
