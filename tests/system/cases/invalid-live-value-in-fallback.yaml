# case: no live values in fallbacks
# expect: 19:44 live value '${battery.data}' outside an event @ components.driver.fallbacks.on_any_fail.do.msg
#   hint: live values take a field of the message that fired an event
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
      on_any_fail: {do: {action: log, msg: "${battery.data}"}}
