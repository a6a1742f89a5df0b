# case: component names are node names
# expect: 18:3 '2nd_driver' is not an identifier: a key must be an identifier @ components.2nd_driver
#   hint: identifiers start with a letter, then letters, digits or _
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
  2nd_driver:
    type: demo.driver
