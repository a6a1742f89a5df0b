# case: a fallback's live value reads a topic its component does not subscribe to
# expect: 19:44 live value '${alerts.data}' reads topic 'alerts', which component 'driver' does not subscribe to @ components.driver.fallbacks.on_any_fail.do.msg
#   hint: latest message of one of its component's inputs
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
      on_any_fail: {do: {action: log, msg: "${alerts.data}"}}
