# Hostile peers (tests/reliability/test_hostile_peers.py): an outside node calls the
# components' services with bad values and floods a watched topic with huge strings.
version: 1
name: hostile

launch:
  activation_timeout: 30.0
  restart: {policy: never}

topics:
  steps: {name: /hostile/steps, type: Float32}
  big: {name: /hostile/big, type: String, qos: {depth: 2}}
  seen: {name: /hostile/seen, type: String, qos: {depth: 10}}

components:
  stepper:
    type: tests.reliability.faulty:Stepper
    outputs: [steps]
    config: {loop_rate: 10.0}
  sink:
    type: tests.reliability.faulty:Sink
    run: event
    inputs: [big]
    outputs: [seen]

events:
  big_seen:
    when: big.data contains "x"
    do: {action: log, msg: "big seen ${big.data}"}
  restart_wait:
    when: big.data == "restart-wait"
    do: {action: restart, component: stepper, wait_time: 2.0}
  restart_long:
    when: big.data == "restart-long"
    do: {action: restart, component: stepper, wait_time: 3000.0}
