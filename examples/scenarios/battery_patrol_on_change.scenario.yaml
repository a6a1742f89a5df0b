# yaml-language-server: $schema=../../schemas/scenario.schema.json
# on_change: low_battery fires on the false→true edge only: three low readings in a row
# fire it once; it fires again only after the level went back above 20 %.
system: ../systems/battery_patrol.yaml
duration: 3.0
steps:
  - {at: 0.0, publish: {topic: battery, msg: {data: 19.0}}}
  - {at: 0.2, publish: {topic: battery, msg: {data: 18.0}}}
  - {at: 0.4, publish: {topic: battery, msg: {data: 17.0}}}
  - {at: 0.5, expect: {event: low_battery, times: 1}}
  - {at: 1.0, publish: {topic: battery, msg: {data: 25.0}}}
  - {at: 1.2, publish: {topic: battery, msg: {data: 16.0}}}
expect:
  - {event: low_battery, times: 2}
  - {event: low_battery, values: {battery.data: 16.0}}
  - {event: low_battery, values: {battery.data: 18.0}, times: 0}
  - {action: driver.halt, times: 2}
live:   # sugar test --live: the scenario plays the battery, so the real one stays silent
  config: {battery: {loop_rate: 0.001}}
