# case: a comparison without a value
# expect: 19:25 bad condition: expected a value (number, 'string', true, false or a list), got the end of the condition @ events.e.when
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
    when: battery.data <
    do: [driver.halt]
