version: 1
args:
  start: {type: float}
  mode: {choices: [eco, sport], default: eco}
components:
  battery:
    type: demo.battery
    config: {initial_level: $(var start)}
