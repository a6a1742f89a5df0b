# case: a system name longer than 64 characters (the Monitor's node name derives from it)
# expect: 5:7 the system name is 300 characters long; the limit is 64 @ name
#   hint: ROS limits the length of node and topic
version: 1
name: ssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssssss
components:
  b: {type: demo.battery}
