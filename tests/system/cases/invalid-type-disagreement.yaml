# case: one topic, two types
# expect: 16:43 topic '/battery_level' is geometry_msgs/msg/Twist here but std_msgs/msg/Float32 at line 7 @ components.driver.inputs[0].type
#   hint: a topic has one type: make them agree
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
    inputs: [{name: /battery_level, type: Twist}]
    outputs: [cmd_vel]
