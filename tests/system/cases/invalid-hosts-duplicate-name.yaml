# case: the same host declared twice (a duplicate key of `hosts`)
# expect: 8:3 duplicate key 'robot' @ hosts.robot
#   hint: it is already set at line 7
version: 1
name: t
hosts:
  robot: {description: board}
  robot: {description: another board, main: true}
components:
  driver:
    type: demo.driver
    host: robot
