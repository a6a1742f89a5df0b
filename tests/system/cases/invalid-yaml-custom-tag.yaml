# case: unknown local tag
# expect: 7:13 expected a map, got the string 'other.yaml' @ components
# expect: 7:13 unsupported YAML tag '!include' @ components
#   hint: only strings, numbers, booleans and null are allowed
version: 1
name: t
components: !include other.yaml
