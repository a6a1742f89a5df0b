version: 1
components:
  b: {type: demo.battery
