# yaml-language-server: $schema=../../schemas/system.schema.json
# Two battery packs from one file: parts/battery_pack.yaml included twice. Its names are
# qualified by the namespace (front_battery, rear_level...) and its ROS names go under it
# (/front/battery_level, /rear/battery_level; the nodes /front/battery and /rear/battery,
# as `sugar status` shows). Arguments set the packs from the command
# line: `sugar run examples/systems/two_batteries.yaml rear_start:=40 threshold:=30`.
version: 1
name: two_batteries

args:
  front_start: {type: float, default: 90.0, description: initial charge of the front pack (%)}
  rear_start: {type: float, default: 35.0, description: initial charge of the rear pack (%)}
  threshold: {type: float, default: 25.0, description: warn below this charge (%)}
  drain: {type: float, default: 2.0, description: discharge rate of both packs (%/s)}

include:
  - file: parts/battery_pack.yaml
    namespace: front
    args: {start: $(var front_start), drain: $(var drain)}
  - file: parts/battery_pack.yaml
    namespace: rear
    args: {start: $(var rear_start), drain: $(var drain)}

topics:
  alerts: {name: /alerts, type: String}

components:
  watcher:
    type: demo.watcher
    run: event
    inputs: [rear_level]
    outputs: [alerts]
    config: {threshold: $(var threshold), above: false}

events:
  rear_low:
    when: rear_level.data < $(var threshold) and front_level.data > $(var threshold)
    on_change: true
    do:
      - action: log
        level: warn
        msg: "rear pack at ${rear_level.data}, front still at ${front_level.data}"
  alert:
    when: alerts.data contains "alert"
    keep_event_delay: 5.0
    do:
      - {action: log, msg: "watcher: ${alerts.data}"}
