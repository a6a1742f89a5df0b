# case: component has no such action
# expect: 21:10 component 'driver' (demo.driver) has no action 'hlt' @ events.e.do[0]
#   hint: did you mean 'halt'?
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
    when: battery.data < 20
    do: [driver.hlt]
