# case: YAML including TOML, from a subfolder, with $(dirname) in the included file
version: 1
name: mixed
launch: {namespace: /robot}
include:
  - {file: parts/pack.toml, namespace: left, args: {start: 40}}
components:
  watcher: {type: demo.watcher, inputs: [left_level]}
