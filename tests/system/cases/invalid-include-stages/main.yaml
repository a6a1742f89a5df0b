# case: later-stage errors inside an included file, at its own path, line and column
# expect: sensor.yaml:10:11 unknown component type 'demo.batery' @ components.front_battery.type
# expect: sensor.yaml:14:14 unknown topic 'front_levl' @ components.front_watcher.inputs[0]
#   hint: did you mean 'front_level'?
# expect: sensor.yaml:15:39 unknown key 'treshold' @ components.front_watcher.config.treshold
# expect: sensor.yaml:18:41 unknown field 'dat' @ events.front_low.when
# expect: sensor.yaml:19:10 has no action 'set_treshold' @ events.front_low.do[0]
# expect: 15:44 unknown component 'front_batery' @ components.driver.depends_on[0]
#   hint: did you mean 'front_battery'?
version: 1
name: stages
include:
  - {file: sensor.yaml, namespace: front}
components:
  driver: {type: demo.driver, depends_on: [front_batery]}
