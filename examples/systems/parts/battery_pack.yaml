# yaml-language-server: $schema=../../../schemas/system.schema.json
# One battery pack: included by two_batteries.yaml twice, under two namespaces (it also
# runs on its own: `sugar run examples/systems/parts/battery_pack.yaml start:=50`).
version: 1
name: battery_pack

args:
  start: {type: float, default: 100.0, description: initial charge (%)}
  drain: {type: float, default: 1.5, description: discharge rate (%/s)}

topics:
  level: {name: /battery_level, type: Float32}
  status: {name: /pack_status, type: String}

components:
  battery:
    type: demo.battery
    outputs: [level]
    config: {loop_rate: 10.0, initial_level: $(var start), drain_per_second: $(var drain)}

events:
  empty:
    when: level.data < 5.0
    on_change: true
    do:
      - {action: publish_message, topic: status, msg: {data: empty}}
      - battery.recharge
