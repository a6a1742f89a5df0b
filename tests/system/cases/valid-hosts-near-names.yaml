# case: host names that are close but distinct, one of exactly 64 characters (the limit)
version: 1
name: t
hosts:
  robot: {description: board, main: true}
  robot_2: {description: second board}
  robot_board_of_the_front_left_wheel_assembly_unit_number_000000_: {description: at the limit}
components:
  a: {type: demo.driver, host: robot}
  b: {type: demo.driver, host: robot_2}
  c: {type: demo.driver, host: robot_board_of_the_front_left_wheel_assembly_unit_number_000000_}
