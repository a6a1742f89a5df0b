# case: a host on a component of a file that declares no hosts
# expect: 11:11 unknown host 'robot' @ components.battery.host
#   hint: declare it under 'hosts:'
version: 1
name: t
topics:
  battery: {name: /battery_level, type: Float32}
components:
  battery:
    type: demo.battery
    host: robot
    outputs: [battery]
