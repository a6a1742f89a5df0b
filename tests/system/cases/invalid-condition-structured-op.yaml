# case: bad operator, structured form
# expect: 20:37 the string '<<' is not one of: ==, !=, <, <=, >, >=, in, not in, contains, not contains, contains_any, contains_all @ events.e.when.op
#   hint: did you mean '<'?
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
    when: {field: battery.data, op: "<<", value: 20}
    do: [driver.halt]
