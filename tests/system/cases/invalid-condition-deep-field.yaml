# case: deep field misspelt
# expect: 20:11 unknown field 'q' in geometry_msgs/msg/Vector3 @ events.e.when
#   hint: valid fields: x, y, z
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
events:
  e:
    when: cmd_vel.linear.q > 1.0
    do: [driver.halt]
