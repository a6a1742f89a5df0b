# case: a cycle
# expect: 19:18 depends_on cycle: battery -> driver -> battery @ components.driver.depends_on[0]
#   hint: remove one of these dependencies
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
    depends_on: [driver]
  driver:
    type: demo.driver
    inputs: [battery]
    outputs: [cmd_vel]
    depends_on: [battery]
