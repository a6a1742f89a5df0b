# case: in takes a list
# expect: 19:26 bad condition: 'in' needs a list, e.g. [1, 2] @ events.e.when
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
    when: alerts.data in 'x'
    do: [driver.halt]
