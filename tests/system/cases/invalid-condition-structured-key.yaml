# case: unknown key in structured form
# expect: 20:62 unknown key 'topc' @ events.e.when.all[1].topc
#   hint: did you mean 'topic'?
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
    when: {all: [{field: battery.data, op: "<", value: 20}, {topc: alerts}]}
    do: [driver.halt]
