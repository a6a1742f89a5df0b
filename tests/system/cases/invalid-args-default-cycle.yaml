# case: argument defaults that refer to each other
# expect: 7:16 argument defaults refer to each other: a → b → a @ args.b.default
version: 1
name: cycle
args:
  a: {default: $(var b)}
  b: {default: $(var a)}
components:
  battery: {type: demo.battery, config: {log_level: $(var a)}}
