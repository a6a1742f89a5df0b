# case: a condition error after a substitution points at the column written
# args: thr:=12.5
# expect: 14:43 unknown topic 'levl' in condition @ events.low.when
#   hint: did you mean 'level'?
version: 1
name: columns
args:
  thr: {type: float}
topics:
  level: {name: /level, type: Float32}
components:
  battery: {type: demo.battery, outputs: [level]}
events:
  low: {when: "level.data < $(var thr) or levl.data > 90", do: [battery.recharge]}
