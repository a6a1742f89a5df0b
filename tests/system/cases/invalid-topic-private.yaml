# case: a private topic name without '/' (~x; ROS accepts only ~/x)
# expect: 7:16 '~x' is not a valid ROS topic name ('~' must be followed by '/') @ topics.mine.name
#   hint: write '~/x' (private to the component)
version: 1
name: t
topics:
  mine: {name: "~x", type: Float32}
components:
  battery: {type: demo.battery, outputs: [mine]}
