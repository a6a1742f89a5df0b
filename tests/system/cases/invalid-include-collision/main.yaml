# case: names that collide after qualification
# expect: sensor.yaml:3:3 topic 'front_level' is defined twice after qualification @ topics.level
#   hint: the first is at
# expect: sensor.yaml:5:3 component 'battery' is defined twice @ components.battery
version: 1
name: collide
include:
  - {file: sensor.yaml, namespace: front}
  - {file: sensor.yaml}
topics:
  front_level: {name: /other, type: Float32}
components:
  battery: {type: demo.battery}
