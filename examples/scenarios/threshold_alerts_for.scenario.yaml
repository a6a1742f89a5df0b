# yaml-language-server: $schema=../../schemas/scenario.schema.json
# threshold_alerts, for + handle_once: still_low fires once the level has stayed below
# 15 % for 1 s (a dip shorter than that does not count), and never again.
system: ../systems/threshold_alerts.yaml
duration: 5.0
steps:
  - {at: 0.0, publish: {topic: level, msg: {data: 14.0}, every: 0.1, until: 0.5}}
  - {at: 0.6, publish: {topic: level, msg: {data: 20.0}}}
  - {at: 1.0, publish: {topic: level, msg: {data: 12.0}, every: 0.1, until: 4.0}}
  - {at: 1.7, expect: {event: still_low, times: 0}}
  - {at: 2.0, expect: {event: still_low, times: 1}}
expect:
  - {event: still_low, times: 1, values: {level.data: 12.0}}
  - {action: battery.recharge, args: {level: 90.0}, times: 1}
  - {log: "recharged after 12.0"}
live:   # sugar test --live: the scenario plays the battery, so the real one stays silent
  config: {battery: {loop_rate: 0.001}}
