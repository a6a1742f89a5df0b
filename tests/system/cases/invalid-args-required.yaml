# case: a required argument without a value stops validation before the later stages
# expect: 7:3 required argument 'level' not given @ args.level
#   hint: pass level:=VALUE on the command line
version: 1
name: required
args:
  level: {type: float, description: the start level}
components:
  battery:
    type: demo.battery
    config: {initial_level: $(var level)}
