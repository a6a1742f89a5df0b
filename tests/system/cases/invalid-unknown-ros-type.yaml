# case: full ROS name that does not exist
# expect: 7:41 no interface 'Float33' in std_msgs.msg @ topics.battery.type
#   hint: did you mean std_msgs/msg/Float32, std_msgs/msg/Float64?
version: 1
name: t
topics:
  battery: {name: /battery_level, type: std_msgs/msg/Float33}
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
