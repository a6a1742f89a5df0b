# The warm-spare tests (tests/reliability/test_spare.py): one publishing component in
# processes mode; a restart takes the launcher's warm spare (launch.spare, default true).
version: 1
name: spare

launch:
  mode: processes
  activation_timeout: 30.0
  restart: {policy: on-failure, max_restarts: 10, window: 60.0, backoff: 0.0}

topics:
  level: {name: /spare/level, type: Float32}

components:
  sp_battery:
    type: demo.battery
    outputs: [level]
    config: {loop_rate: 20.0}
