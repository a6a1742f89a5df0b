# case: an undeclared $(var) inside a longer string, and a whole-value one
# expect: 14:23 undeclared argument 'sped' @ components.driver.config.speed
#   hint: did you mean 'speed'?
# expect: 17:41 undeclared argument 'limit' @ events.low.when
#   hint: declare it under args
version: 1
name: undeclared
args:
  speed: {type: float, default: 0.5}
components:
  driver:
    type: demo.driver
    config:
      speed: "fast is $(var sped)"
events:
  low:
    when: driver_level.data < 1 and x < $(var limit)
    do: [driver.set_speed]
