# case: argument misspelt
# expect: 22:19 driver.set_speed needs argument(s): speed @ events.e.do[0].action
# expect: 22:44 unknown argument 'sped' of driver.set_speed @ events.e.do[0].args.sped
#   hint: did you mean 'speed'?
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
    do: [{action: driver.set_speed, args: {sped: 1.0}}]
