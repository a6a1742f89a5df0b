# yaml-language-server: $schema=../../schemas/scenario.schema.json
# threshold_alerts, keep_event_delay: alert_raised fires at most once every 2 s, however
# many alerts arrive.
system: ../systems/threshold_alerts.yaml
duration: 4.0
steps:
  - {at: 0.0, publish: {topic: alerts, msg: {data: "alert: level 24.0"}}}
  - {at: 0.5, publish: {topic: alerts, msg: {data: "alert: level 22.0"}}}
  - {at: 1.5, publish: {topic: alerts, msg: {data: "alert: level 18.0"}}}
  - {at: 1.9, expect: {event: alert_raised, times: 1}}
  - {at: 2.5, publish: {topic: alerts, msg: {data: "alert: level 14.0"}}}
expect:
  - {event: alert_raised, times: 2}
  - {log: "watcher says: alert: level 24.0"}
  - {log: "watcher says: alert: level 14.0"}
  - {log: "watcher says: alert: level 22.0", times: 0}
live:   # sugar test --live: the scenario plays the battery, so the real one stays silent
  config: {battery: {loop_rate: 0.001}}
