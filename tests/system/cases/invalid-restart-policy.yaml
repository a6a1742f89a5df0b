# case: bad restart policy
# expect: 18:21 the string 'sometimes' is not one of: never, on-failure, always @ launch.restart.policy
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
  restart: {policy: sometimes}
