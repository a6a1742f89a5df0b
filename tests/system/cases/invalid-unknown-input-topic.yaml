# case: input topic key misspelt
# expect: 16:14 unknown topic 'batery' @ components.driver.inputs[0]
#   hint: did you mean 'battery'?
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
    inputs: [batery]
    outputs: [cmd_vel]
