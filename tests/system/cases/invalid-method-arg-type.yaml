# case: argument of the wrong type
# expect: 20:51 argument 'speed' of driver.set_speed is float; got 'fast' @ events.e.do[0].args.speed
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
    do: [{action: driver.set_speed, args: {speed: fast}}]
