# case: two host names longer than 64 characters (the control plane names a share by its first
# 64: these two would be one host)
# expect: 9:3 the host name is 66 characters long; the limit is 64 @ hosts.robot_board_of_the_front_left_wheel_assembly_unit_number_0000000_a
#   hint: two longer names could be one host
# expect: 10:3 the host name is 66 characters long; the limit is 64 @ hosts.robot_board_of_the_front_left_wheel_assembly_unit_number_0000000_b
version: 1
name: t
hosts:
  robot_board_of_the_front_left_wheel_assembly_unit_number_0000000_a: {description: front}
  robot_board_of_the_front_left_wheel_assembly_unit_number_0000000_b: {description: rear}
components:
  front: {type: demo.driver, host: robot_board_of_the_front_left_wheel_assembly_unit_number_0000000_a}
  rear: {type: demo.driver, host: robot_board_of_the_front_left_wheel_assembly_unit_number_0000000_b}
