# The control-plane tests' system: a slow battery and a driver. low_battery fires only when
# triggered by hand (the level starts at 50 and barely drains); recovered is hosted by the
# driver (processes mode: in the driver's process) and fires after battery.recharge(90).
version: 1
name: control_demo

topics:
  battery: {name: /control_demo/battery, type: Float32}
  cmd_vel: {name: /control_demo/cmd_vel, type: Twist}

components:
  battery:
    type: demo.battery
    outputs: [battery]
    config: {loop_rate: 10.0, initial_level: 50.0, drain_per_second: 0.01}
  driver:
    type: demo.driver
    inputs: [battery]
    outputs: [cmd_vel]
    depends_on: [battery]
    config: {speed: 0.3}

events:
  low_battery:
    when: battery.data < 20.0
    on_change: true
    do:
      - driver.halt
      - action: log
        msg: "battery at ${battery.data:.2f} (raw ${battery.data})"
  recovered:
    when: battery.data >= 80.0
    on_change: true
    do: [driver.resume]
