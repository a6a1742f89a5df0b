# case: a mis-indented key gets a hint about indentation
# expect: 9:4 invalid YAML: did not find expected key (while parsing a block mapping)
#   hint: check the indentation near this line
version: 1
name: t
components:
  a:
    type: demo.battery
   outputs: []
