# case: a YAML boolean is not a condition; a number is not an action
# expect: 9:11 expected a condition (a string like 'battery.data < 20' @ events.e.when
# expect: 10:10 expected an action ('component.method' or a map with 'action'), got an integer @ events.e.do[0]
version: 1
name: t
components: {battery: {type: demo.battery}}
events:
  e:
    when: yes
    do: [3]
