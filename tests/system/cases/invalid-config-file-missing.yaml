# case: config_file not found
# expect: 18:18 config file 'nowhere.yaml' not found @ components.driver.config_file
#   hint: looked for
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
    config_file: nowhere.yaml
