# case: a system split over two hosts, with on_host_lost
version: 1
name: t
hosts:
  robot: {description: the robot's board, address: 10.0.0.2}
  base: {description: the base station, main: true}
topics:
  battery: {name: /battery_level, type: Float32}
  cmd_vel: {name: /cmd_vel, type: Twist}
components:
  battery:
    type: demo.battery
    host: robot
    outputs: [battery]
  driver:
    type: demo.driver
    host: base
    inputs: [battery]
    outputs: [cmd_vel]
    depends_on: [battery]
events:
  low:
    when: battery.data < 20
    do: battery.recharge
on_host_lost:
  - {action: log, msg: a host went silent, level: warn}
  - {action: stop, component: driver}
