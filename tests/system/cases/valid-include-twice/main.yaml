# case: one sensor file included twice (two namespaces), referred to by qualified names
# args: rear_start:=60
version: 1
name: twice
args:
  rear_start: {type: float, default: 50.0}
include:
  - {file: sensor.yaml, namespace: front}
  - file: $(dirname)/sensor.yaml
    namespace: rear
    args: {start: $(var rear_start), drain: 1}
components:
  driver:
    type: demo.driver
    inputs: [front_level]
    depends_on: [front_battery, rear_watcher]
events:
  both_low:
    when: front_level.data < 20 and rear_level.data < 20
    do: [front_battery.recharge, {action: log, msg: "rear at ${rear_level.data}"}]
