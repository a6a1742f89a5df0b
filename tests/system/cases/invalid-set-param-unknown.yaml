# case: set_param of a missing config field
# expect: 21:55 unknown parameter 'sped' of demo.driver @ events.e.do[0].name
#   hint: did you mean 'speed'?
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
    do: [{action: set_param, component: driver, name: sped, value: 1.0}]
