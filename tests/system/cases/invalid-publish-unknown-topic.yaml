# case: publish on a missing topic
# expect: 21:43 unknown topic 'alert' @ events.e.do[0].topic
#   hint: did you mean 'alerts'?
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
    do: [{action: publish_message, topic: alert, msg: {data: x}}]
