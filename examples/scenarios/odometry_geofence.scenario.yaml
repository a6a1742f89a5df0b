# yaml-language-server: $schema=../../schemas/scenario.schema.json
# odometry_geofence: leaving x > 2 m halts the driver and publishes an alert, once per exit.
system: ../systems/odometry_geofence.yaml
duration: 3.0
steps:
  - {at: 0.0, publish: {topic: odom, msg: {pose: {pose: {position: {x: 1.0}}}}}}
  - {at: 0.5, publish: {topic: odom, msg: {pose: {pose: {position: {x: 2.5}}}}}}
  - {at: 0.6, publish: {topic: odom, msg: {pose: {pose: {position: {x: 2.6}}}}}}
  - {at: 0.6, expect: {event: left_geofence, times: 1}}
expect:
  - {event: left_geofence, times: 1, values: {odom.pose.pose.position.x: 2.5}}
  - {action: driver.halt, times: 1}
  - {published: {topic: alerts, msg: {data: "left the geofence"}}}
  - {log: "geofence: x = 2.5"}
live:   # sugar test --live: the scenario plays the odometry, so the real one stays silent
  config: {odometry: {loop_rate: 0.001}}
