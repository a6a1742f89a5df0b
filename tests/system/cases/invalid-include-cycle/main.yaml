# case: main.yaml includes a.yaml, which includes main.yaml
# expect: a.yaml:3:12 include cycle: main.yaml → a.yaml → main.yaml @ include[0].file
version: 1
name: cycle
include:
  - {file: a.yaml, namespace: a}
components:
  driver: {type: demo.driver}
