# case: speed out of 0..2
# expect: 17:21 speed=5.0 does not satisfy in_range(0.0, 2.0) @ components.driver.config.speed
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
    config: {speed: 5.0}
