# The dashboard tests' system: a slow battery and a driver (as the control-plane tests), an
# alarm topic the tests publish on (the `alarm` event fires on a value above 5), and a
# camera topic the tests publish Images on.
version: 1
name: ui_demo

topics:
  battery: {name: /ui_demo/battery, type: Float32}
  cmd_vel: {name: /ui_demo/cmd_vel, type: Twist}
  alarm: {name: /ui_demo/alarm, type: Float32}
  camera: {name: /ui_demo/camera, type: Image}

components:
  battery:
    type: demo.battery
    outputs: [battery]
    config: {loop_rate: 10.0, initial_level: 50.0, drain_per_second: 0.01}
  driver:
    type: demo.driver
    inputs: [battery, alarm, camera]
    outputs: [cmd_vel]
    depends_on: [battery]
    config: {speed: 0.3}

events:
  alarm_high:
    when: alarm.data > 5.0
    on_change: true
    do:
      - action: log
        msg: "alarm at ${alarm.data:.1f}"
  low_battery:
    when: battery.data < 20.0
    on_change: true
    do: [driver.halt]
