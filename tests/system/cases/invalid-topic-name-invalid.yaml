# case: not a ROS topic name
# expect: 9:18 '/my alerts' is not a valid ROS topic name @ topics.alerts.name
#   hint: e.g. /battery_level
version: 1
name: t
topics:
  battery: {name: /battery_level, type: Float32}
  cmd_vel: {name: /cmd_vel, type: Twist}
  alerts: {name: /my alerts, type: String}
components:
  battery:
    type: demo.battery
    outputs: [battery]
  driver:
    type: demo.driver
    inputs: [battery]
    outputs: [cmd_vel]
