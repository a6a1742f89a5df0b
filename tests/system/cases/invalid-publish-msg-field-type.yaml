# case: message field of the wrong type
# expect: 20:63 'data' is string; an integer 5 does not fit @ events.e.do[0].msg.data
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
    do: [{action: publish_message, topic: alerts, msg: {data: 5}}]
