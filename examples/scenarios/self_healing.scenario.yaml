# yaml-language-server: $schema=../../schemas/scenario.schema.json
# self_healing: flaky_alive fires on the first message only (handle_once); a component
# failure runs the fallback's first action, fix().
system: ../systems/self_healing.yaml
duration: 3.0
steps:
  - {at: 0.1, publish: {topic: flaky_out, msg: {data: 1.5}, every: 0.1, until: 1.0}}
  - {at: 0.2, expect: {event: flaky_alive, times: 1}}
  - {at: 2.0, status: {component: flaky, level: component_fail}}
expect:
  - {event: flaky_alive, times: 1}
  - {log: "flaky publishes 1.5"}
  - {action: flaky.fix, times: 1}
  - {action: flaky.restart, times: 0}
