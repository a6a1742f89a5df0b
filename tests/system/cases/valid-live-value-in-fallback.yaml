# case: live values in fallbacks read the latest message of the component's own inputs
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
      on_any_fail: {do: {action: log, msg: "battery at ${battery.data}"}}
