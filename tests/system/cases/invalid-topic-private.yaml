# case: a private topic name (~x)
# expect: 7:16 '~x': private topic names (~) are not supported @ topics.mine.name
#   hint: a topic is shared by components: write i
version: 1
name: t
topics:
  mine: {name: "~x", type: Float32}
components:
  battery: {type: demo.battery, outputs: [mine]}
