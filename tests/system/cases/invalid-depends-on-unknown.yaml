# case: depends_on a missing component
# expect: 18:18 unknown component 'batery' @ components.driver.depends_on[0]
#   hint: did you mean 'battery'?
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
    depends_on: [batery]
