cmake_minimum_required(VERSION 3.16)
project(sugarcoat_interfaces)

# The ROS wheels live in the venv prefix of the interpreter that runs the build.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)
execute_process(
  COMMAND "${Python3_EXECUTABLE}" -c "import sys; print(sys.prefix)"
  OUTPUT_VARIABLE VENV_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE)
list(APPEND CMAKE_PREFIX_PATH "${VENV_PREFIX}")
set(ENV{AMENT_PREFIX_PATH} "${VENV_PREFIX}")
set(PYTHON_EXECUTABLE "${Python3_EXECUTABLE}")

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(service_msgs REQUIRED)

# The wheels export generator_py targets whose include dirs point into the wheel build
# container; point them at this interpreter instead.
foreach(tgt
    builtin_interfaces::builtin_interfaces__rosidl_generator_py
    service_msgs::service_msgs__rosidl_generator_py)
  if(TARGET ${tgt})
    set_target_properties(${tgt} PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${Python3_INCLUDE_DIRS};${Python3_NumPy_INCLUDE_DIRS}")
  endif()
endforeach()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ComponentStatus.msg"
  "msg/ComponentRuntime.msg"
  "msg/SystemState.msg"
  "msg/EventFiring.msg"
  "srv/ExecuteMethod.srv"
  "srv/ConfigureFromFile.srv"
  "srv/ReplaceTopic.srv"
  "srv/ControlCommand.srv"
  "srv/GetFirings.srv"
)

ament_package()
