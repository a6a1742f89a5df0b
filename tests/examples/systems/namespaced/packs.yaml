# pack.yaml twice: nodes /front/battery, /front/flaky, /rear/battery, /rear/flaky.
version: 1
name: packs
launch: {activation_timeout: 30.0}
include:
  - {file: pack.yaml, namespace: front}
  - {file: pack.yaml, namespace: rear}
events:
  front_low:
    when: front_level.data < 10.0
    on_change: true
    do: [front_battery.recharge, {action: log, msg: "front recharged"}]
  rear_low:
    when: rear_level.data < 10.0
    on_change: true
    do: [rear_battery.recharge, {action: log, msg: "rear recharged"}]
