# case: durations NaN, infinite, negative or above their maximum (SECURITY.md)
# expect: 22:23 activation_timeout is NaN: expected a finite number, got NaN @ launch.activation_timeout
#   hint: NaN is not a valid duration or rate
# expect: 23:22 restart backoff is infinite: expected a finite number, got infinity @ launch.restart.backoff
#   hint: durations and rates are bounded: see SEC
# expect: 23:41 restart max_backoff out of bounds: expected 0 <= restart max_backoff < @ launch.restart.max_backoff
#   hint: durations are at most 3600 s (see SECURI
# expect: 23:55 restart window is NaN: expected a finite number, got NaN @ launch.restart.window
#   hint: NaN is not a valid duration or rate
# expect: 32:43 restart wait_time out of bounds: expected 0 <= restart wait_time <= 36 @ components.battery.fallbacks.on_any_fail.do[0].wait_time
#   hint: durations are at most 3600 s (see SECURI
# expect: 36:10 the event's 'for' is NaN: expected a finite number, got NaN @ events.low.for
#   hint: NaN is not a valid duration or rate
# expect: 37:23 keep_event_delay out of bounds: expected 0 <= keep_event_delay <= 3600 @ events.low.keep_event_delay
#   hint: durations are at most 3600 s (see SECURI
# expect: 39:58 restart wait_time is infinite: expected a finite number, got infinity @ events.low.do[0].wait_time
#   hint: durations and rates are bounded: see SEC
# expect: 40:90 must be > 0, got -inf @ events.low.do[1].duration
version: 1
name: t
launch:
  activation_timeout: .nan
  restart: {backoff: .inf, max_backoff: 7200, window: .nan}
topics:
  battery: {name: /battery_level, type: Float32}
components:
  battery:
    type: demo.battery
    outputs: [battery]
    fallbacks:
      on_any_fail:
        do: [{action: restart, wait_time: 1000000000}]
events:
  low:
    when: battery.data < 20
    for: .nan
    keep_event_delay: 3601
    do:
      - {action: restart, component: battery, wait_time: .inf}
      - {action: publish_message, topic: battery, msg: {data: 1.0}, rate: 2.0, duration: -.inf}
