# case: a component on an undeclared host
# expect: 14:11 unknown host 'robt' @ components.battery.host
#   hint: did you mean 'robot'?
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
    host: robt
    outputs: [battery]
  reader:
    type: demo.driver
    host: base
    inputs: [battery]
