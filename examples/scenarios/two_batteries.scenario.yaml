# yaml-language-server: $schema=../../schemas/scenario.schema.json
# two_batteries (args and includes): with threshold:=30, rear_low warns once when the rear
# pack drops below 30 % while the front one is above; an empty rear pack is recharged by
# its own included `empty` event (rear_empty, qualified by the namespace).
system: ../systems/two_batteries.yaml
args: {threshold: 30}
duration: 3.0
steps:
  - {at: 0.0, publish: {topic: front_level, msg: {data: 90.0}, every: 0.5}}
  - {at: 0.1, publish: {topic: rear_level, msg: {data: 35.0}}}
  - {at: 0.5, publish: {topic: rear_level, msg: {data: 28.0}}}
  - {at: 0.7, publish: {topic: rear_level, msg: {data: 27.0}}}
  - {at: 0.8, expect: {event: rear_low, times: 1}}
  - {at: 1.5, publish: {topic: /rear/battery_level, msg: {data: 4.0}}}
expect:
  - {event: rear_low, times: 1, values: {rear_level.data: 28.0, front_level.data: 90.0}}
  - {log: "rear pack at 28.0, front still at 90.0"}
  - {event: rear_empty, times: 1}
  - {action: rear_battery.recharge, times: 1}
  - {action: front_battery.recharge, times: 0}
  - {published: {topic: rear_status, msg: {data: empty}}}
live:   # sugar test --live: the scenario plays both packs, so the real ones stay silent
  config: {front_battery: {loop_rate: 0.001}, rear_battery: {loop_rate: 0.001}}
