# case: config key misspelt
# expect: 18:14 unknown key 'speeed' @ components.driver.config.speeed
#   hint: did you mean 'speed'?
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
    config: {speeed: 1.0}
