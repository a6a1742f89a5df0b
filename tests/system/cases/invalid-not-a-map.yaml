# case: top level is a list
# expect: 3:1 expected a map at the top level, got a list
- version: 1
- name: t
