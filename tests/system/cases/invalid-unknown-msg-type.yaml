# case: type misspelt
# expect: 7:41 unknown message type 'Flaot32' @ topics.battery.type
#   hint: did you mean 'Float32'?
version: 1
name: t
topics:
  battery: {name: /battery_level, type: Flaot32}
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
