# case: 'args:' and 'include:' written without a value are errors, not ignored
# expect: 6:6 expected a map of argument name to declaration, got null @ args
# expect: 7:9 expected a list of {file, namespace, args} @ include
version: 1
name: nulls
args:
include:
components:
  battery: {type: demo.battery}
