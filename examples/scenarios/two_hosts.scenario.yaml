# yaml-language-server: $schema=../../schemas/scenario.schema.json
# two_hosts: the battery (robot) drains below 20 %, and the base's event halts the driver
# and publishes an alert with the level; the event runs once, on the main host. (Host loss
# and on_host_lost need real launchers: tests/hosts.)
system: ../systems/two_hosts.yaml
description: a low battery on the robot halts the base's driver and alerts once
duration: 4.0
steps:
  - {at: 0.5, publish: {topic: battery, msg: {data: 27.0}}}
  - {at: 1.0, publish: {topic: battery, msg: {data: 19.5}}}
  - {at: 1.0, expect: [{event: low_battery, times: 1}, {action: driver.halt, times: 1}]}
  - {at: 2.0, publish: {topic: battery, msg: {data: 18.0}}}
expect:
  - {event: low_battery, times: 1}
  - {event: low_battery, values: {battery.data: 19.5}}
  - {action: driver.halt, times: 1}
  - {published: {topic: alerts, msg: {data: "battery low: 19.5"}}}
live:   # sugar test --live: the scenario plays the battery, so the real one stays silent
  config: {battery: {loop_rate: 0.001}}
