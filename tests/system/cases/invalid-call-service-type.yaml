# case: service type misspelt
# expect: 21:56 unknown interface type 'std_srvs/srv/Trigerr' @ events.e.do[0].type
#   hint: no interface
version: 1
name: t
topics:
  battery: {name: /battery_level, type: Float32}
  cmd_vel: {name: /cmd_vel, type: Twist}
  alerts: {name: /alerts, type: String}
components:
  battery:
    type: demo.battery
    outputs: [battery]
  driver:
    type: demo.driver
    inputs: [battery]
    outputs: [cmd_vel]
events:
  e:
    when: battery.data < 20
    do: [{action: call_service, service: /reset, type: std_srvs/srv/Trigerr}]
