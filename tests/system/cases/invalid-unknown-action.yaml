# case: action name misspelt
# expect: 21:19 unknown action 'lgo' @ events.e.do[0].action
#   hint: did you mean 'log'?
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
    do: [{action: lgo, msg: hi}]
