# case: an include that does not exist; a bad include entry
# expect: 10:12 cannot include nope.yaml: no such file @ include[0].file
#   hint: relative to the including file
# expect: 11:23 unknown key 'namespce' @ include[1].namespce
#   hint: did you mean 'namespace'?
# expect: 12:34 'front-left' is not a namespace @ include[2].namespace
version: 1
name: missing
include:
  - {file: nope.yaml}
  - {file: main.yaml, namespce: x}
  - {file: main.yaml, namespace: front-left}
components:
  driver: {type: demo.driver}
