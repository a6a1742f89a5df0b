# case: bad run type
# expect: 16:10 the string 'timer' is not one of: timed, event, server, action_server @ components.driver.run
#   hint: did you mean 'timed'?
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
    run: timer
    inputs: [battery]
    outputs: [cmd_vel]
