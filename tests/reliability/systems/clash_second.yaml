# Another system with the same node names: it must refuse to start.
version: 1
name: clash_second
topics:
  level: {name: /clash_second_level, type: Float32}
  cmd: {name: /clash_second_cmd, type: Twist}
components:
  battery:
    type: demo.battery
    outputs: [level]
    config: {loop_rate: 10.0, drain_per_second: 0.01}
  driver:
    type: demo.driver
    inputs: [level]
    outputs: [cmd]
    depends_on: [battery]
