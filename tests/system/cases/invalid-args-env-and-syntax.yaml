# case: an unset environment variable without a default; malformed substitutions
# expect: 12:25 environment variable 'SUGAR_MODE' is not set @ components.battery.config.log_level
#   hint: give a default: $(env SUGAR_MODE DEFAULT)
# expect: 13:56 unclosed substitution @ components.driver.config.log_level
# expect: 15:13 unknown substitution '$(vra x)' @ topics.t.name
#   hint: did you mean 'var'?
version: 1
name: envs
components:
  battery:
    type: demo.battery
    config: {log_level: $(env SUGAR_MODE)}
  driver: {type: demo.driver, config: {log_level: "info$(var x"}}
topics:
  t: {name: $(vra x), type: Float32}
