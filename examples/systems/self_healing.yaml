# yaml-language-server: $schema=../../schemas/system.schema.json
# A flaky component reports a component failure ~1 s after each activation; its
# fallbacks first try its own `fix()`, then a restart, and log when they give up. Each
# component runs in its own process.
#
# What happens, in ~3 s: at the first fault fix() does not help (twice), the restart
# brings flaky back (HEALTHY); ~1 s later the fault is back and flaky is worn out
# (`wear_out: 3`: from its 3rd activation on, a restart does not clear the fault):
# fix() twice, restart twice, then the fallbacks give up and log "flaky gave up". The
# failure stays reported; everything keeps running until Ctrl-C.
version: 1
name: self_healing

launch:
  mode: processes
  activation_timeout: 15.0
  restart: {policy: on-failure, max_restarts: 3, window: 30.0, backoff: 0.2, max_backoff: 2.0}

topics:
  flaky_out: {name: /flaky_value, type: Float32}

components:
  flaky:
    type: demo.flaky
    outputs: [flaky_out]
    config: {loop_rate: 10.0, fail_after: 1.0, fix_works: false, wear_out: 3}
    fallbacks:
      on_component_fail: {do: [fix, restart], max_retries: 2}
      on_giveup: {do: {action: log, level: error, msg: "flaky gave up"}}

events:
  flaky_alive:
    when: flaky_out
    handle_once: true
    do: {action: log, msg: "flaky publishes ${flaky_out.data}"}
