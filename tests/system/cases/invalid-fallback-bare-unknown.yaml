# case: fallback names the component's own action
# expect: 19:32 'stpo' is not an action of component 'driver' (demo.driver) @ components.driver.fallbacks.on_any_fail.do[1]
#   hint: did you mean 'stop'?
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
      on_any_fail: {do: [halt, stpo]}
