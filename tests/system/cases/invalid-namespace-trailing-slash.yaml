# case: a namespace ending with '/'
# expect: 6:21 '/x/' is not a valid ROS namespace (it ends with '/') @ launch.namespace
#   hint: remove the trailing '/': write '/x'
version: 1
name: t
launch: {namespace: /x/}
components:
  battery: {type: demo.battery}
