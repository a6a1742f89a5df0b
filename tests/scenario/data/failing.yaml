# A scenario that fails on purpose (named *.yaml, not *.scenario.yaml: not collected).
system: ../../../examples/systems/battery_patrol.yaml
duration: 3.0
steps:
  - {at: 1.0, publish: {topic: battery, msg: {data: 19.0}}}
  - {at: 0.5, expect: {event: low_battery}}
expect:
  - {event: low_battery, times: 2}
  - {action: driver.resume}
  - {published: {topic: alerts, msg: {data: "battery empty"}}}
  - {log: "battery at 19"}
