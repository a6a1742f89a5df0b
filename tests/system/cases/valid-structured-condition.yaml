# case: structured conditions, inline topics, merge keys, every built-in action
version: 1
name: structured

topics:
  battery: {name: /battery_level, type: std_msgs/msg/Float32}
  alerts: {name: /alerts, type: String, qos: {depth: 0, history: keep_all, durability: transient_local}}
components:
  battery:
    type: demo.battery
    outputs: [battery]
    config: &cfg {loop_rate: 5.0, drain_per_second: 2.0}
  driver:
    type: demo.driver
    inputs: [battery]
    outputs: [{name: /cmd_vel, type: Twist}]
    depends_on: [battery]
    fallbacks:
      on_any_fail: {do: [resume, restart], max_retries: 2}
      on_system_fail: {do: {action: set_param, name: speed, value: 0.1}}
events:
  low:
    when: {all: [{field: battery.data, op: "<", value: 20}, {not: {topic: alerts}}]}
    for: 0.5
    do:
      - {action: driver.set_speed, args: {speed: "${battery.data}"}}
      - {action: publish_message, topic: alerts, msg: {data: "low at ${battery.data}"}, rate: 2.0, duration: 1.0}
      - {action: stop, component: driver}
      - {action: reconfigure, component: driver, config: {speed: 0.2}}
      - {action: set_params, component: driver, params: {speed: 0.1, turn_rate: 0.0}}
      - {action: call_service, service: /reset, type: std_srvs/srv/SetBool, request: {data: true}}
      - {action: log, level: debug, msg: "x"}
  either:
    when: battery.data in [1, 2.5] or alerts.data contains 'low' or alerts.data not in ["a", "b"]
    do: driver.halt
  merged:
    when: battery.data > 90
    do:
      - action: reconfigure
        component: battery
        config: {<<: *cfg, initial_level: 50.0}
