# The hosts tests' system: a battery on host robot, a driver on the main host base that
# depends on it (across hosts). charged (Monitor-owned: a log and a method of the battery)
# runs on base and calls battery.set_drain on robot over ExecuteMethod; low_battery is
# hosted by the driver. park (never true: run by `sugar trigger`) stops robot's battery from
# base's Monitor, over robot's control services.
version: 1
name: split_demo

hosts:
  base: {description: the base station, main: true}
  robot: {description: the robot's board}

topics:
  battery: {name: /split_demo/battery, type: Float32}
  cmd_vel: {name: /split_demo/cmd_vel, type: Twist}

components:
  battery:
    type: demo.battery
    host: robot
    outputs: [battery]
    config: {loop_rate: 10.0, initial_level: 50.0, drain_per_second: 0.01}
  driver:
    type: demo.driver
    host: base
    inputs: [battery]
    outputs: [cmd_vel]
    depends_on: [battery]
    config: {speed: 0.3}

events:
  charged:
    when: battery.data > 40.0
    handle_once: true
    do:
      - {action: log, msg: "battery at ${battery.data:.1f} seen on base"}
      - {action: battery.set_drain, args: {rate: 0.02}}
  moving:
    when: cmd_vel.linear.x > 100.0
    do: [{action: log, msg: never}]
  park:
    when: battery.data < -1.0
    do: [{action: stop, component: battery}, {action: log, msg: parked}]
  low_battery:
    when: battery.data < 20.0
    on_change: true
    do: [driver.halt]

on_host_lost:
  - {action: log, msg: "on_host_lost ran", level: warn}
