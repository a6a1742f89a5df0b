# case: misspelt key
# expect: 16:5 missing required key 'type' @ components.driver
# expect: 16:5 unknown key 'tpye' @ components.driver.tpye
#   hint: did you mean 'type'?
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
    tpye: demo.driver
    inputs: [battery]
    outputs: [cmd_vel]
