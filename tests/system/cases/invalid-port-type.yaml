# case: demo.battery's output port takes a Float32, not a String
# expect: 11:15 output type std_msgs/msg/String is not accepted by the component's ports @ components.battery.outputs[0]
#   hint: accepts std_msgs/msg/Float32
version: 1
name: t
topics:
  alerts: {name: /alerts, type: String}
components:
  battery:
    type: demo.battery
    outputs: [alerts]
