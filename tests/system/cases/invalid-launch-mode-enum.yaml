# case: bad launch mode
# expect: 19:9 the string 'thread' is not one of: threads, processes @ launch.mode
#   hint: did you mean 'threads'?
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
launch:
  mode: thread
