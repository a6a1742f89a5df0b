# case: reconfigure a missing component
# expect: 21:43 unknown component 'drive' @ events.e.do[0].component
#   hint: did you mean 'driver'?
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
    do: [{action: reconfigure, component: drive, config: {speed: 1.0}}]
