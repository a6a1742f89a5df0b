# A battery sensor, included twice by main.yaml (also a system file of its own).
version: 1
name: sensor
args:
  start: {type: float, default: 80.0}
  drain: {type: float, default: 2.0}
topics:
  level: {name: /battery_level, type: Float32}
  alerts: {name: /alerts, type: String}
components:
  battery:
    type: demo.battery
    outputs: [level]
    config: {initial_level: $(var start), drain_per_second: $(var drain)}
  watcher:
    type: demo.watcher
    run: event
    inputs: [level]
    outputs: [alerts]
    depends_on: [battery]
    config_file: watcher.yaml
    fallbacks:
      on_any_fail: {do: [restart, battery.recharge]}
events:
  low:
    when: {all: [{field: level.data, op: "<", value: 10}, "alerts.data contains 'low'"]}
    do:
      - {action: log, msg: "low: ${level.data}"}
      - {action: publish_message, topic: alerts, msg: {data: reset}}
      - {action: restart, component: battery}
      - {action: reconfigure, component: watcher, config_file: watcher.yaml}
