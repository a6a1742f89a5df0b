# case: errors inside an included file are reported at its own path, line and column
# expect: sensor.yaml:14:25 undeclared argument 'strt' @ components.watcher.config.threshold
#   hint: did you mean 'start'?
version: 1
name: inside
include:
  - {file: sensor.yaml, namespace: front}
components:
  driver: {type: demo.driver}
