# case: on_host_lost is checked like every action list
# expect: 15:31 unknown component 'drivr' @ on_host_lost[0].component
#   hint: did you mean 'driver'?
# expect: 16:14 unknown action 'lgo' @ on_host_lost[1].action
version: 1
name: t
hosts:
  robot: {description: board}
  base: {description: station}
components:
  driver:
    type: demo.driver
    host: base
on_host_lost:
  - {action: stop, component: drivr}
  - {action: lgo, msg: hi}
