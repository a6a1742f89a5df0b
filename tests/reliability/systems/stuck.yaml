# Shutdown with a stuck component (tests/reliability/test_shutdown.py): after "hang" on
# /stuck/cmd, the stubborn hanger's executor never returns, whatever it is asked.
version: 1
name: stuck

launch:
  activation_timeout: 30.0
  restart: {policy: never}

topics:
  cmd: {name: /stuck/cmd, type: String}

components:
  hanger:
    type: tests.reliability.faulty:Hanger
    config: {loop_rate: 10.0, stubborn: true}
  victim:
    type: demo.flaky
    config: {loop_rate: 5.0, fail_after: 0.0}

events:
  hang:
    when: cmd.data == "hang"
    do: hanger.hang_now
