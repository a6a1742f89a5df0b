# case: import path that does not import
# expect: 14:11 cannot import module 'no_such_pkg.mod' for 'no_such_pkg.mod:Thing': No module named 'no_such_pkg' @ components.driver.type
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
    type: "no_such_pkg.mod:Thing"
    inputs: [battery]
    outputs: [cmd_vel]
