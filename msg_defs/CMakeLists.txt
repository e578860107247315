cmake_minimum_required(VERSION 3.21)
project(afforddex_msgs)

# pip route: the ROS 2 Jazzy wheels install ament and rosidl into site-packages'
# prefix (the virtualenv). Find those prefixes from the interpreter and make
# them visible to find_package and to ament's environment lookups. On a ROS
# workstation (colcon, sourced setup) nothing here is needed and it is a no-op.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
execute_process(
  COMMAND "${Python3_EXECUTABLE}" -c
    "import sys, os; print(';'.join(sorted({os.path.abspath(os.path.join(p, '..', '..', '..')) for p in sys.path if p.endswith('site-packages') and os.path.isdir(os.path.join(p, '..', '..', '..', 'share', 'ament_cmake'))})))"
  OUTPUT_VARIABLE AFFORDDEX_WHEEL_PREFIXES
  OUTPUT_STRIP_TRAILING_WHITESPACE)
if(AFFORDDEX_WHEEL_PREFIXES)
  message(STATUS "afforddex_msgs: ROS 2 wheel prefixes: ${AFFORDDEX_WHEEL_PREFIXES}")
  list(PREPEND CMAKE_PREFIX_PATH ${AFFORDDEX_WHEEL_PREFIXES})
  set(_ament_prefix "$ENV{AMENT_PREFIX_PATH}")
  foreach(_prefix ${AFFORDDEX_WHEEL_PREFIXES})
    if(_ament_prefix)
      set(_ament_prefix "${_prefix}:${_ament_prefix}")
    else()
      set(_ament_prefix "${_prefix}")
    endif()
  endforeach()
  set(ENV{AMENT_PREFIX_PATH} "${_ament_prefix}")
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Instruction.msg"
  "msg/DexGrasp.msg"
  "msg/TrajectoryControllerStatus.msg"
  "srv/ParseIntention.srv"
  "srv/GenerateAffordance.srv"
  "srv/PlanGrasp.srv"
  "srv/LeapPosition.srv"
  "srv/LeapVelocity.srv"
  "srv/LeapEffort.srv"
  "srv/LeapPosVel.srv"
  "srv/LeapPosVelEff.srv"
  "action/ExecuteGrasp.action"
  DEPENDENCIES std_msgs geometry_msgs sensor_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()

# The wheels' exported targets name the include directory of the container
# they were built in. Point every such Python generator target that names a
# missing directory at this interpreter's Python and NumPy headers.
get_property(_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_target ${_imported})
  if(_target MATCHES "__rosidl_generator_py$")
    get_target_property(_includes ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    set(_missing FALSE)
    foreach(_dir ${_includes})
      if(NOT _dir MATCHES "^\\$<" AND NOT EXISTS "${_dir}")
        set(_missing TRUE)
      endif()
    endforeach()
    if(_missing)
      set_target_properties(${_target} PROPERTIES
        INTERFACE_INCLUDE_DIRECTORIES "${Python3_INCLUDE_DIRS};${Python3_NumPy_INCLUDE_DIRS}")
    endif()
  endif()
endforeach()
