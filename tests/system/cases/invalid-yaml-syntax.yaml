# case: unclosed flow sequence
# expect: 7:1 invalid YAML: did not find expected ',' or ']' (while parsing a flow sequence)
version: 1
name: t
components:
  a: {type: demo.battery, outputs: [x
