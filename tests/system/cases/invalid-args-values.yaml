# case: defaults and choices that do not fit their type, an unknown type, a bad key
# expect: 12:33 argument 'speed' is float: expected a finite number, got 'fast' @ args.speed.default
# expect: 13:44 argument 'mode' is fast, not one of: slow, medium @ args.mode.default
# expect: 14:17 unknown argument type 'double' @ args.level.type
#   hint: one of: str, int, float, bool
# expect: 15:22 unknown key 'defualt' @ args.count.defualt
#   hint: did you mean 'default'?
# expect: 16:38 argument 'flag' is bool: expected true or false, got 1 @ args.flag.choices[1]
version: 1
name: values
args:
  speed: {type: float, default: fast}
  mode: {choices: [slow, medium], default: fast}
  level: {type: double}
  count: {type: int, defualt: 3}
  flag: {type: bool, choices: [true, 1]}
components:
  battery: {type: demo.battery}
