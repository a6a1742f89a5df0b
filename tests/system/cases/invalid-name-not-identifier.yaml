# case: name must be an identifier
# expect: 5:7 'my-robot' is not an identifier @ name
#   hint: identifiers start with a letter, then letters, digits or _
version: 1
name: my-robot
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
