# tools/sim_node/: ilmr-sim-node, the bundled simulator as a ROS 2 node over
# Cyclone DDS (ros2's message types and conversions).
add_executable(ilmr-sim-node ilmr_sim_node.cpp)
target_link_libraries(ilmr-sim-node PRIVATE ilmr_sim ilmr_ros2 CLI11::CLI11 fmt::fmt)
target_include_directories(ilmr-sim-node PRIVATE ${PROJECT_SOURCE_DIR})
