# case: an included file that does not parse: the parse error is in that file
# expect: broken.yaml:4:1 invalid YAML
version: 1
name: parse
include: [{file: broken.yaml, namespace: b}]
components:
  driver: {type: demo.driver}
