# case: field misspelt
# expect: 20:11 unknown field 'dta' in std_msgs/msg/Float32 @ events.e.when
#   hint: did you mean 'data'? valid fields: data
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
    when: battery.dta < 20
    do: [driver.halt]
