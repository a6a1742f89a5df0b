# case: one document only
# expect: 4:1 invalid YAML: but found another document (expected a single document in the stream)
version: 1
---
name: t
