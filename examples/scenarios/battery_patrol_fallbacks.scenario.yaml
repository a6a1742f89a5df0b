# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The driver's fallbacks: a component failure is healed by its first fallback action,
# restart (component actions succeed offline); no event fires without battery data.
system: ../systems/battery_patrol.yaml
duration: 2.0
steps:
  - {at: 0.5, status: {component: driver, level: component_fail}}
  - {at: 0.5, expect: {action: driver.restart, times: 0}}
expect:
  - {action: driver.restart, times: 1}
  - {action: driver.stop, times: 0}
  - {event: low_battery, times: 0}
  - {log: "recovered the component"}
