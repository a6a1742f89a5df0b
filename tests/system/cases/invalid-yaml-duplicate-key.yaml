# case: a key written twice
# expect: 14:3 duplicate key 'battery' @ components.battery
#   hint: it is already set at line 11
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
  battery:
    type: demo.battery
  driver:
    type: demo.driver
    inputs: [battery]
    outputs: [cmd_vel]
