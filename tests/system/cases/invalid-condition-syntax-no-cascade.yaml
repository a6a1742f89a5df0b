# case: a condition syntax error is reported alone (its live values are not "unwatched")
# expect: 12:25 bad condition: unexpected '=' @ events.close.when
#   hint: comparison is '=='
version: 1
name: t
topics:
  distance: {name: /distance, type: Float32}
components:
  battery: {type: demo.battery, outputs: [distance]}
events:
  close:
    when: distance.data =< 0.5
    do: {action: log, msg: "close at ${distance.data}"}
