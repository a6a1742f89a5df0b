# yaml-language-server: $schema=../../schemas/system.schema.json
# A driver moves forward; a simulated odometry integrates its commands. When the robot
# leaves the 2 m geofence the driver halts and an alert is published (within ~5 s).
version: 1
name: odometry_geofence

topics:
  cmd_vel: {name: /cmd_vel, type: Twist}
  odom: {name: /odom, type: Odometry, qos: {depth: 5, reliability: reliable}}
  alerts: {name: /geofence_alerts, type: String}

components:
  driver:
    type: demo.driver
    outputs: [cmd_vel]
    config: {loop_rate: 10.0, speed: 0.5}
  odometry:
    type: demo.odometry
    inputs: [cmd_vel]
    outputs: [odom]
    depends_on: [driver]
    config: {loop_rate: 20.0, start_x: 0.0, start_y: 0.0}

events:
  left_geofence:
    when: odom.pose.pose.position.x > 2.0
    on_change: true
    do:
      - driver.halt
      - action: publish_message
        topic: alerts
        msg: {data: "left the geofence"}
      - action: log
        msg: "geofence: x = ${odom.pose.pose.position.x}"
