# yaml-language-server: $schema=../../schemas/scenario.schema.json
# camera_brightness, for + handle_once: too_dark fires once the brightness has stayed
# below 25 % for 0.5 s (a shorter dip does not count) and raises the camera's gain;
# bright_again fires once the brightness is above 35 %, and neither fires again.
system: ../systems/camera_brightness.yaml
duration: 4.0
steps:
  - {at: 0.0, publish: {topic: brightness, msg: {data: 30.0}}}
  - {at: 0.2, publish: {topic: brightness, msg: {data: 20.0}, every: 0.1, until: 0.4}}
  - {at: 0.5, publish: {topic: brightness, msg: {data: 28.0}}}
  - {at: 0.9, expect: {event: too_dark, times: 0}}
  - {at: 1.0, publish: {topic: brightness, msg: {data: 18.0}, every: 0.1, until: 2.0}}
  - {at: 1.8, expect: {event: too_dark, times: 1}}
  - {at: 2.5, publish: {topic: brightness, msg: {data: 72.0}, every: 0.1, until: 3.5}}
expect:
  - {event: too_dark, times: 1, values: {brightness.data: 18.0}}
  - {action: camera.set_gain, args: {gain: 4.0}, times: 1}
  - {log: "too dark (18.0 %): gain raised to 4"}
  - {event: bright_again, times: 1, values: {brightness.data: 72.0}}
  - {log: "bright again: 72.0 %"}
live:   # sugar test --live: the scenario plays the meter, so the real camera stays dark
  config: {camera: {loop_rate: 0.1}}
