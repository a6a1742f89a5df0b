# yaml-language-server: $schema=../../schemas/system.schema.json
# A battery drains; a watcher turns threshold crossings into String alerts. Events react
# to the alerts: one only after the alert state has held for a while (`for`), one at most
# every few seconds (`keep_event_delay`).
version: 1
name: threshold_alerts

topics:
  level: {name: /battery_level, type: Float32}
  alerts: {name: /battery_alerts, type: String}

components:
  battery:
    type: demo.battery
    outputs: [level]
    config: {loop_rate: 10.0, initial_level: 30.0, drain_per_second: 4.0, min_level: 0.0}
  watcher:
    type: demo.watcher
    run: event
    inputs: [level]
    outputs: [alerts]
    config: {threshold: 25.0, above: false}

events:
  alert_raised:
    when: alerts.data contains "alert"
    keep_event_delay: 2.0
    do:
      - action: log
        level: warn
        msg: "watcher says: ${alerts.data}"
  still_low:
    when: level.data < 15.0
    for: 1.0
    handle_once: true
    do:
      - {action: battery.recharge, args: {level: 90.0}}
      - action: log
        msg: "recharged after ${level.data}"
