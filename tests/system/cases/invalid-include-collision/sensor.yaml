version: 1
topics:
  level: {name: /level, type: Float32}
components:
  battery: {type: demo.battery, outputs: [level]}
