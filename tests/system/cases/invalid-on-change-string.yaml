# case: boolean expected
# expect: 20:16 expected true or false, got the string 'yes' @ events.e.on_change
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
    on_change: "yes"
    do: [driver.halt]
