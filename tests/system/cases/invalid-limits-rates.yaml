# case: rates outside [0.001, max] Hz in a config and in actions
# expect: 18:25 loop_rate out of bounds: expected 0.001 <= loop_rate <= 1000 Hz, got 1 @ components.battery.config.loop_rate
#   hint: rates are between 0.001 and 1000 Hz (see
# expect: 18:51 heartbeat_rate is infinite: expected a finite number, got infinity @ components.battery.config.heartbeat_rate
#   hint: durations and rates are bounded: see SEC
# expect: 23:75 publish_message rate out of bounds: expected 0.001 <= publish_message @ events.low.do[0].rate
#   hint: rates are between 0.001 and 1000 Hz (see
# expect: 24:55 loop_rate is NaN: expected a finite number, got NaN @ events.low.do[1].name
#   hint: NaN is not a valid duration or rate
version: 1
name: t
topics:
  battery: {name: /battery_level, type: Float32}
components:
  battery:
    type: demo.battery
    outputs: [battery]
    config: {loop_rate: 1.0e-300, heartbeat_rate: .inf}
events:
  low:
    when: battery.data < 20
    do:
      - {action: publish_message, topic: battery, msg: {data: 1.0}, rate: 1000000000}
      - {action: set_param, component: battery, name: loop_rate, value: .nan}
