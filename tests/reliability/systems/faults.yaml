# The fault tests' system (tests/reliability/test_faults.py), run in both modes.
# Components misbehave on request through /faults/cmd (String), and take NaN, empty and
# huge messages on /faults/img (Image), /faults/num (Float32).
version: 1
name: faults

launch:
  mode: threads
  activation_timeout: 30.0
  restart: {policy: on-failure, max_restarts: 5, window: 60.0, backoff: 0.0}

topics:
  cmd: {name: /faults/cmd, type: String, qos: {depth: 50}}
  img: {name: /faults/img, type: Image, qos: {depth: 2}}
  num: {name: /faults/num, type: Float32, qos: {depth: 50}}
  seen: {name: /faults/seen, type: String, qos: {depth: 100}}
  steps: {name: /faults/steps, type: Float32}

components:
  sink:
    type: tests.reliability.faulty:Sink
    run: event
    inputs: [cmd, img, num]
    outputs: [seen]
    config: {raise_on: boom}
    fallbacks:
      on_component_fail: {do: fix}
  stepper:
    type: tests.reliability.faulty:Stepper
    outputs: [steps]
    config: {loop_rate: 10.0}
    fallbacks:
      on_component_fail: {do: fix}
  fragile:
    type: tests.reliability.faulty:Fragile
    config: {loop_rate: 2.0}
    fallbacks:
      on_component_fail: {do: bad_fix, max_retries: 2}
      on_giveup: {do: {action: log, level: error, msg: "fragile gave up"}}
  hanger:
    type: tests.reliability.faulty:Hanger
    config: {loop_rate: 10.0}
  victim:
    type: demo.flaky
    config: {loop_rate: 5.0, fail_after: 0.0}

events:
  act_boom:
    when: cmd.data == "act_boom"
    do: sink.explode
  act_boom_mixed:
    when: cmd.data == "act_boom2"
    do:
      - sink.explode
      - {action: log, msg: "after explode"}
  step_fault:
    when: cmd.data == "step_boom"
    do: stepper.arm
  fragile_fail:
    when: cmd.data == "fragile"
    do: fragile.fail_now
  hang:
    when: cmd.data == "hang"
    do: hanger.hang_now
  poke:
    when: cmd.data == "poke"
    do:
      - hanger.ping
      - {action: log, msg: "poked hanger"}
  call_black_hole:
    when: cmd.data == "call"
    do:
      - action: call_service
        service: /faults/black_hole
        type: std_srvs/srv/Trigger
        request: {}
      - {action: log, msg: "black hole call ended"}
  after_call:
    when: cmd.data == "after"
    do: {action: log, msg: "monitor still alive"}
  empty_text:
    when: cmd.data == ""
    do: {action: log, msg: "empty string seen"}
  img_seen:
    when: img.height > 0
    do: {action: log, msg: "image ${img.height}x${img.width} ${img.encoding}"}
  num_low:
    when: num.data < 20.0
    do: {action: log, msg: "num low ${num.data}"}
  num_any:
    when: num
    do: {action: log, msg: "num any ${num.data}"}
  echo:
    when: cmd.data contains "echo:"
    do: {action: log, msg: "echo ${cmd.data}"}
