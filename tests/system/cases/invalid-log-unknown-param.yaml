# case: a parameter of log misspelt
# expect: 22:10 missing required key 'msg' @ events.e.do[0]
# expect: 22:24 unknown key 'mesage' @ events.e.do[0].mesage
#   hint: did you mean 'msg'?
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
    do: [{action: log, mesage: hi}]
