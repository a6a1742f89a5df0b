# case: topics ROS or Sugarcoat use, given another type
# expect: 13:30 topic '/rosout' is /rosout, which ROS or Sugarcoat already uses with t @ topics.log.type
#   hint: choose another topic name
# expect: 14:43 topic '/parameter_events' is /parameter_events, which ROS or Sugarcoat @ topics.params.type
#   hint: choose another topic name
# expect: 15:36 topic 'battery/status' is /x/battery/status, which ROS or Sugarcoat al @ topics.st.type
#   hint: choose another topic name
# expect: 19:15 output type std_msgs/msg/String is not accepted by the component's ports @ components.battery.outputs[0]
version: 1
name: t
launch: {namespace: /x}
topics:
  log: {name: /rosout, type: String}
  params: {name: /parameter_events, type: Float32}
  st: {name: battery/status, type: Float32}
components:
  battery:
    type: demo.battery
    outputs: [log, params, st]
