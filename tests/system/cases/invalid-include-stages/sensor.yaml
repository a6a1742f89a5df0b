version: 1
name: sensor
launch: {mode: processes}
args:
  start: {type: float, default: 80.0}
topics:
  level: {name: /battery_level, type: Float32}
components:
  battery:
    type: demo.batery
    outputs: [level]
  watcher:
    type: demo.watcher
    inputs: [levl]
    config: {threshold: $(var start), treshold: 1}
events:
  low:
    when: level.data < $(var start) and level.dat > 3
    do: [watcher.set_treshold]
