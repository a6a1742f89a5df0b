# case: live value from a topic the event does not watch
# expect: 20:29 live value '${cmd_vel.linear.x}' reads topic 'cmd_vel', which the event's condition does not watch @ events.e.do[0].msg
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
    do: [{action: log, msg: "speed ${cmd_vel.linear.x}"}]
