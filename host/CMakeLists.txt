# host/: the one robot stack between the runtime and the tools. RobotStack
# assembles body -> HAL -> runtime -> VM and runs the tick with its safety
# rules; the bodies are the simulator (SimBody) and a ROS 2 robot (BusBody,
# in ilmr_host_ros2 so that only what drives a robot links DDS); the pacer
# is the one wall-clock pacer; the motion recorder and the run's outputs
# (event log, trace, driven path, plot) are observers the host owns.
add_library(ilmr_host STATIC motion_recorder.cpp pacer.cpp robot_stack.cpp run_outputs.cpp)
target_link_libraries(ilmr_host PUBLIC ilmr_commands ilmr_sim PRIVATE fmt::fmt)
target_include_directories(ilmr_host PUBLIC ${PROJECT_SOURCE_DIR})

add_library(ilmr_host_ros2 INTERFACE)
target_link_libraries(ilmr_host_ros2 INTERFACE ilmr_host ilmr_ros2)
