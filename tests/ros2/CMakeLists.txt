# tests/ros2/: the ROS 2 bus. Every test runs in a private network namespace
# with only loopback (netns.sh, the suite's emulator; Cyclone configured by
# cyclonedds-lo.xml): unit tests of the options and conversions, the backend
# against a fake robot over real DDS (tests/ros2/fake_robot.h), the host's
# RobotStack on it (its tick's rules and its controlled stop), and end to end ilmr-run driving
# ilmr-sim-node in another process (e2e.sh), with faults.
set(ILMR_NETNS "${CMAKE_CURRENT_SOURCE_DIR}/netns.sh")

add_executable(ros2_tests ros2_units_test.cpp ros2_bus_test.cpp ros2_host_test.cpp)
target_link_libraries(ros2_tests PRIVATE ilmr_host_ros2 ilmr_bytecode GTest::gtest GTest::gtest_main)
target_include_directories(ros2_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(ros2_tests PRIVATE ILMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(ros2_tests PROPERTIES CROSSCOMPILING_EMULATOR "${ILMR_NETNS}")
gtest_discover_tests(ros2_tests WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}" DISCOVERY_TIMEOUT 60
                     NO_PRETTY_VALUES PROPERTIES TIMEOUT 60)
# Labels (tests/CMakeLists.txt): all in a network namespace; the bus tests
# wait on DDS in real time.
ilmr_label_tests(ros2_tests
  SLOW Ros2Bus.StaleOdometryBlocksMotionAndZeroesTheCommand Ros2Bus.MissingOrNonFiniteScansBlockMotion
  REALTIME Ros2Bus.* Ros2Host.*
  NETWORK *)

add_executable(ilmr-ros2-probe ros2_probe.cpp)
target_link_libraries(ilmr-ros2-probe PRIVATE ilmr_ros2 fmt::fmt)

# End to end: each case starts the sim node and ilmr-run itself, bounded by
# `timeout`, and kills what it started.
foreach(case drive kill nan jump foreign sigint harmful estop)
  add_test(NAME ros2.e2e.${case}
           COMMAND "${ILMR_NETNS}" bash "${CMAKE_CURRENT_SOURCE_DIR}/e2e.sh" ${case}
                   "$<TARGET_FILE:ilmr-run>" "$<TARGET_FILE:ilmr-sim-node>"
                   "$<TARGET_FILE:ilmr-ros2-probe>" "${CMAKE_CURRENT_BINARY_DIR}/e2e-${case}")
  set_tests_properties(ros2.e2e.${case} PROPERTIES TIMEOUT 150 WORKING_DIRECTORY
                                                   "${PROJECT_SOURCE_DIR}"
                                                   LABELS "slow;realtime;network")
endforeach()
