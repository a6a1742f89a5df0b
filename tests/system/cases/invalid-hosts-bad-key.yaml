# case: an unknown key in a host
# expect: 8:32 unknown key 'mian' @ hosts.base.mian
#   hint: did you mean 'main'?
version: 1
name: t
hosts:
  robot: {description: board}
  base: {description: station, mian: true}
components:
  driver:
    type: demo.driver
    host: base
