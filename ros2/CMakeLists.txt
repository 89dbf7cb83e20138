# ros2/: the HAL backend for a ROS 2 robot over Cyclone DDS (no ROS
# installation). The ROS message types are IDL (ros2_msgs.idl) compiled at
# build time by Cyclone's idlc into C (ros2_msgs.c/.h in the build tree).
enable_language(C)
find_package(CycloneDDS REQUIRED)
find_program(ILMR_IDLC idlc REQUIRED)
set(ILMR_ROS2_GEN "${CMAKE_CURRENT_BINARY_DIR}/gen/ros2")
add_custom_command(
  OUTPUT "${ILMR_ROS2_GEN}/ros2_msgs.c" "${ILMR_ROS2_GEN}/ros2_msgs.h"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${ILMR_ROS2_GEN}"
  COMMAND ${ILMR_IDLC} -o "${ILMR_ROS2_GEN}" "${CMAKE_CURRENT_SOURCE_DIR}/ros2_msgs.idl"
  DEPENDS ros2_msgs.idl
  COMMENT "idlc: ROS 2 message types (ros2/ros2_msgs.idl)"
  VERBATIM)
add_library(ilmr_ros2_msgs STATIC "${ILMR_ROS2_GEN}/ros2_msgs.c")
# Generated C: the project's C++ warning flags do not apply.
set_target_properties(ilmr_ros2_msgs PROPERTIES LINKER_LANGUAGE C COMPILE_OPTIONS "")
target_include_directories(ilmr_ros2_msgs PUBLIC "${CMAKE_CURRENT_BINARY_DIR}/gen")
target_link_libraries(ilmr_ros2_msgs PUBLIC CycloneDDS::ddsc)

add_library(ilmr_ros2 STATIC ros2_options.cpp dds.cpp convert.cpp ros2_backend.cpp)
target_link_libraries(ilmr_ros2 PUBLIC ilmr_hal ilmr_ros2_msgs fmt::fmt)
