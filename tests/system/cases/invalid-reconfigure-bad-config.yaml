# case: reconfigure with a bad value
# expect: 20:67 speed=9.0 does not satisfy in_range(0.0, 2.0) @ events.e.do[0].config.speed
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
    when: battery.data < 20
    do: [{action: reconfigure, component: driver, config: {speed: 9.0}}]
