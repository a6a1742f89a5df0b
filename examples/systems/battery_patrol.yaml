# yaml-language-server: $schema=../../schemas/system.schema.json
# The spec's complete example: a battery drains; when it is low the driver halts and an
# alert is published; when it is recharged the driver resumes.
version: 1
name: battery_patrol

launch:
  mode: threads
  namespace: ""
  activation_timeout: 10.0
  restart:
    policy: on-failure
    max_restarts: 3
    window: 60.0
    backoff: 0.5
    max_backoff: 8.0

topics:
  battery: {name: /battery_level, type: Float32}
  cmd_vel: {name: /cmd_vel, type: Twist, qos: {depth: 10, reliability: reliable}}
  alerts:  {name: /alerts, type: String}

components:
  battery:
    type: demo.battery
    outputs: [battery]
    config: {loop_rate: 10.0, initial_level: 27.0, drain_per_second: 1.5}
  driver:
    type: demo.driver
    inputs: [battery]
    outputs: [cmd_vel]
    depends_on: [battery]
    config: {speed: 0.3}
    fallbacks:
      on_component_fail: {do: [restart, stop], max_retries: 3}
      on_giveup: {do: {action: log, msg: "driver gave up"}}

events:
  low_battery:
    when: battery.data < 20.0
    on_change: true
    do:
      - driver.halt
      - action: publish_message
        topic: alerts
        msg: {data: "battery low"}
      - action: log
        msg: "battery at ${battery.data}"
  recovered:
    when: battery.data >= 80.0 and not alerts
    on_change: true
    do: [driver.resume]
