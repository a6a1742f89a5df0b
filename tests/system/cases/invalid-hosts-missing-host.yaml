# case: hosts declared, a component without one
# expect: 16:3 component 'reader' has no host @ components.reader
#   hint: add 'host:' with one of: robot, base
version: 1
name: t
hosts:
  robot: {description: the robot's board}
  base: {description: the base station}
topics:
  battery: {name: /battery_level, type: Float32}
components:
  battery:
    type: demo.battery
    host: robot
    outputs: [battery]
  reader:
    type: demo.driver
    inputs: [battery]
