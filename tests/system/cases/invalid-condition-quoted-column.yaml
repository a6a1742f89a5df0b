# case: column inside a quoted string
# expect: 19:34 bad condition: expected a topic or a field, got 'and' @ events.e.when
version: 1
name: t
topics:
  battery: {name: /battery_level, type: Float32}
  cmd_vel: {name: /cmd_vel, type: Twist}
  alerts: {name: /alerts, type: String}
components:
  battery:
    type: demo.battery
    outputs: [battery]
  driver:
    type: demo.driver
    inputs: [battery]
    outputs: [cmd_vel]
events:
  e:
    when: "battery.data < 20 and and alerts"
    do: [driver.halt]
