# yaml-language-server: $schema=../../schemas/system.schema.json
# A camera watches a scene at dusk; a brightness meter measures each image. When the
# images stay too dark, an event raises the camera's gain, and another one logs when the
# images are bright again. Each component runs in its own process: the 320×240 images go
# from the camera's process to the meter's through shared memory (`launch.shm_delivery`,
# the default), not through DDS — unless something outside the two (say `ros2 topic echo
# /camera/image`) subscribes to them too.
#
# What happens, in ~2 s: the light falls from 30 % by 5 % a second (to a floor of 10 %);
# the brightness follows (light × gain, gain 1). Below 25 % for 0.5 s, `too_dark` sets the
# gain to 4 and logs it: the brightness jumps above 35 % (~90 %, then down to 40 % as the
# light reaches its floor), and `bright_again` logs it.
version: 1
name: camera_brightness

launch:
  mode: processes
  activation_timeout: 15.0

topics:
  image: {name: /camera/image, type: Image}
  brightness: {name: /camera/brightness, type: Float32}

components:
  camera:
    type: demo.camera
    outputs: [image]
    config: {loop_rate: 15.0, width: 320, height: 240, initial_light: 30.0,
             dusk_per_second: 5.0, min_light: 10.0, gain: 1.0}
  meter:
    type: demo.brightness
    run: event
    inputs: [image]
    outputs: [brightness]

events:
  too_dark:
    when: brightness.data < 25.0
    for: 0.5
    handle_once: true
    do:
      - {action: camera.set_gain, args: {gain: 4.0}}
      - action: log
        level: warn
        msg: "too dark (${brightness.data} %): gain raised to 4"
  bright_again:
    when: brightness.data > 35.0
    handle_once: true
    do:
      - action: log
        msg: "bright again: ${brightness.data} %"
