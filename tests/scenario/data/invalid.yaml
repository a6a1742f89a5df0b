system: ../../../examples/systems/battery_patrol.yaml
steps:
  - {at: 0.0, publish: {topic: batery, msg: {data: 50.0}}}
  - {at: 1.0, publish: {topic: battery, msg: {dat: 19.0}}}
  - {at: 2.0, expect: {event: low_batery, times: 1}}
  - {at: 3.0, status: {component: driver, level: broken}}
expect:
  - {action: driver.hallt}
  - {event: low_battery, log: "x"}
