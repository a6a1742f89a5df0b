# A long-lived system with the node names battery and driver (tests/reliability/test_node_clash.py).
version: 1
name: clash_first
topics:
  level: {name: /clash_first_level, type: Float32}
  cmd: {name: /clash_first_cmd, type: Twist}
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
