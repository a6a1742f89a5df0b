# case: a tab in the indentation gets a hint
# expect: 7:1 invalid YAML: found character that cannot start any token
#   hint: line 7 is indented with a tab: YAML indents with spaces only
version: 1
name: t
components:
	a:
    type: demo.battery
