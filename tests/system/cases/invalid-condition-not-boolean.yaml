# case: a float field alone
# expect: 20:11 'battery.data' is float, not a boolean @ events.e.when
#   hint: compare it, e.g. battery.data > 0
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
    when: battery.data and alerts
    do: [driver.halt]
