# case: arguments passed to an included file: unknown, not fitting, a required one missing
# expect: 11:32 sensor.yaml declares no argument 'strat' @ include[0].args.strat
#   hint: did you mean 'start'?
# expect: 12:39 argument 'start' is float: expected a finite number, got 'full' @ include[1].args.start
# expect: 13:38 argument 'mode' is race, not one of: eco, sport @ include[2].args.mode
# expect: 14:5 required argument 'start' of sensor.yaml not given @ include[3]
#   hint: declared at
version: 1
name: args
include:
  - {file: sensor.yaml, args: {strat: 1.0}}
  - {file: sensor.yaml, args: {start: full}}
  - {file: sensor.yaml, args: {mode: race, start: 2}}
  - file: sensor.yaml
    namespace: d
components:
  driver: {type: demo.driver}
