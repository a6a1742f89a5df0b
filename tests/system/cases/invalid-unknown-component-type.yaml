# case: entry point misspelt
# expect: 15:11 unknown component type 'demo.drivr' @ components.driver.type
#   hint: did you mean 'demo.driver'?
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
    type: demo.drivr
    inputs: [battery]
    outputs: [cmd_vel]
