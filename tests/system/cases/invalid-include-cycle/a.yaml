version: 1
include:
  - {file: main.yaml, namespace: back}
