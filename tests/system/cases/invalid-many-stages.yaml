# case: errors from several stages in one file, all reported
# expect: 15:5 unknown key 'tpye' @ components.driver.tpye
#   hint: did you mean 'type'?
# expect: 15:5 missing required key 'type' @ components.driver
# expect: 12:27 unknown message type 'Flaot32' @ topics.level.type
#   hint: did you mean 'Float32'?
# expect: 16:18 unknown component 'batery' @ components.driver.depends_on[0]
# expect: 20:10 unknown component 'planer' @ events.low.do[0]
version: 1
name: many
topics:
  level: {name: /l, type: Flaot32}
components:
  driver:
    tpye: demo.driver
    depends_on: [batery]
events:
  low:
    when: level.dat < 3
    do: [planer.replan]
