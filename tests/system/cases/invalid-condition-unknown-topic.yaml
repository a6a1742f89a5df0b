# case: topic misspelt
# expect: 20:11 unknown topic 'batery' in condition @ events.e.when
#   hint: did you mean 'battery'?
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
    when: batery.data < 20
    do: [driver.halt]
