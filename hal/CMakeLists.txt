# hal/: the robot-independent hardware abstraction: ilmr_hal is the interface
# the runtime talks to (pose, scans, fixes, actuators, modes) and the one
# checking layer in front of a robot. Depends on grammar/ and model/; the
# simulator (simulator/) and a ROS 2 robot (ros2/) implement its backend.
add_library(ilmr_hal STATIC hal.cpp protective_field.cpp)
target_link_libraries(ilmr_hal PUBLIC ilmr_model Eigen3::Eigen)
