# yaml-language-server: $schema=../../schemas/scenario.schema.json
# self_healing: flaky_alive fires on the first message only (handle_once). The fallbacks
# as the file describes them: at the first fault fix() does not help (twice) and the
# restart brings flaky back; at the second fault flaky is worn out (its restart does not
# help either): fix twice, restart twice, then the fallbacks give up and log it.
system: ../systems/self_healing.yaml
duration: 4.0
results:               # what flaky's actions return offline (fix_works: false, wear_out)
  flaky.fix: false
  flaky.restart: [true, false]
steps:
  - {at: 0.1, publish: {topic: flaky_out, msg: {data: 1.5}, every: 0.1, until: 1.0}}
  - {at: 0.2, expect: {event: flaky_alive, times: 1}}
  - {at: 1.0, status: {component: flaky, level: component_fail}}
  - {at: 1.5, expect: [{action: flaky.fix, times: 2}, {action: flaky.restart, times: 1}]}
  - {at: 2.0, status: {component: flaky, level: component_fail}}
  - {at: 2.35, expect: {log: "flaky gave up", times: 0}}
expect:
  - {event: flaky_alive, times: 1}
  - {log: "flaky publishes 1.5"}
  - {action: flaky.fix, times: 4}
  - {action: flaky.restart, times: 3}
  - {log: "flaky gave up", times: 1}
