# case: at least one component
# expect: 5:13 must not be empty: give at least one component @ components
version: 1
name: t
components: {}
