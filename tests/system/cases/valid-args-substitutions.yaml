# case: args of every type, command-line values, defaults built from other args and env
# args: speed:=1.5 verbose:=true
# env: ROBOT=r2
version: 1
name: args_demo
args:
  speed: {type: float, default: 0.5, description: driving speed (m/s)}
  threshold: {type: int, default: 20}
  verbose: {type: bool, default: false}
  robot: {default: $(env ROBOT r1), description: the robot's name}
  topic: {default: /$(var robot)/level}
  mode: {choices: [fast, slow], default: slow}
topics:
  level: {name: $(var topic), type: Float32}
components:
  battery:
    type: demo.battery
    outputs: [level]
    config: {initial_level: $(var threshold), log_level: $(env LOG info)}
  driver:
    type: demo.driver
    config: {speed: $(var speed)}
events:
  low:
    when: level.data < $(var threshold)
    do:
      - {action: driver.set_speed, args: {speed: $(var speed)}}
      - {action: log, msg: "$(var robot) in $(var mode) mode at ${level.data}, cost $$(none)"}
