# yaml-language-server: $schema=../../schemas/system.schema.json
# One system over two machines (docs/deployment.md): the battery runs on the robot's board,
# the driver on the base station, the main host, which runs the events. Run one share on
# each machine (same ROS_DOMAIN_ID, a network where DDS discovery crosses):
#   robot$ sugar run examples/systems/two_hosts.yaml --host robot
#   base$  sugar run examples/systems/two_hosts.yaml --host base
# The driver waits for the robot's battery to be ACTIVE; when the battery is low the base
# halts the driver and publishes an alert; if the robot goes silent for 2.5 s the base
# logs it, stops the driver and publishes an alert.
version: 1
name: two_hosts

hosts:
  base: {description: the base station, main: true}
  robot: {description: the robot's board}

topics:
  battery: {name: /battery_level, type: Float32}
  cmd_vel: {name: /cmd_vel, type: Twist}
  alerts: {name: /alerts, type: String}

components:
  battery:
    type: demo.battery
    host: robot
    outputs: [battery]
    config: {loop_rate: 10.0, initial_level: 27.0, drain_per_second: 1.5}
  driver:
    type: demo.driver
    host: base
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
      - action: publish_message
        topic: alerts
        msg: {data: "battery low: ${battery.data}"}

on_host_lost:
  - {action: log, msg: "a host of two_hosts went silent", level: warn}
  - {action: stop, component: driver}
  - action: publish_message
    topic: alerts
    msg: {data: "a host went silent"}
