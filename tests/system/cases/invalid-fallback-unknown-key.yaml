# case: misspelt fallback level
# expect: 19:7 unknown key 'on_component_fial' @ components.driver.fallbacks.on_component_fial
#   hint: did you mean 'on_component_fail'?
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
    fallbacks:
      on_component_fial: {do: restart}
