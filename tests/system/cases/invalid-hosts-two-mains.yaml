# case: two main hosts
# expect: 8:38 host 'base' is main, and so is 'robot' @ hosts.base.main
#   hint: one host is main
version: 1
name: t
hosts:
  robot: {description: board, main: true}
  base: {description: station, main: true}
topics:
  battery: {name: /battery_level, type: Float32}
components:
  battery:
    type: demo.battery
    host: robot
    outputs: [battery]
  reader:
    type: demo.driver
    host: base
    inputs: [battery]
