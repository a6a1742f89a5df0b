# case: no arbitrary YAML tags
# expect: 6:7 expected a string, got a list @ name
# expect: 6:7 unsupported YAML tag 'tag:yaml.org,2002:python/object/apply:os.system' @ name
#   hint: only plain maps, lists and scalars are allowed
version: 1
name: !!python/object/apply:os.system [echo hi]
components:
  a: {type: demo.battery}
