# case: missing )
# expect: 19:39 bad condition: expected ')', got the end of the condition @ events.e.when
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
    when: (battery.data < 20 or alerts
    do: [driver.halt]
