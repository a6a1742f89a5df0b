# case: a whole-value substitution keeps the argument's type: a str reaches a float field
# args: name:=fast
# expect: 12:14 expected float @ components.driver.config.speed
version: 1
name: typed
args:
  name: {type: str}
components:
  driver:
    type: demo.driver
    config:
      speed: $(var name)
