# yaml-language-server: $schema=../../schemas/scenario.schema.json
# battery_patrol: when the battery drops below 20 % the driver halts, an alert is published
# and the level is logged; back at 80 % (and no fresh alert) the driver resumes.
system: ../systems/battery_patrol.yaml
description: low battery halts the driver and alerts; a recharge resumes it
duration: 6.0
steps:
  - {at: 0.5, publish: {topic: battery, msg: {data: 50.0}}}
  - {at: 1.0, publish: {topic: battery, msg: {data: 19.0}}}
  - {at: 1.0, expect: [{event: low_battery, times: 1}, {action: driver.halt, times: 1}]}
  - {at: 4.0, publish: {topic: battery, msg: {data: 85.0}}}
  - {at: 4.0, expect: {action: driver.resume, times: 1}}
expect:
  - {event: low_battery, times: 1}
  - {event: low_battery, values: {battery.data: 19.0}}
  - {action: driver.halt, times: 1}
  - {published: {topic: alerts, msg: {data: "battery low"}}}
  - {log: "battery at 19"}
  - {event: recovered, times: 1}
  - {action: driver.resume, times: 1}
live:   # sugar test --live: the scenario plays the battery, so the real one stays silent
  config: {battery: {loop_rate: 0.001}}
