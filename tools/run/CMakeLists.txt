# tools/run/: ilmr-run, the task runner on the host (simulator or ROS 2) (run_session is a
# library so tests/run can call it without a process).
add_library(ilmr_run_session STATIC run_session.cpp replay.cpp journal.cpp path_files.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(ilmr_run_session PUBLIC ilmr_host_ros2 ilmr_driver ilmr_bytecode PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
target_include_directories(ilmr_run_session PUBLIC ${PROJECT_SOURCE_DIR})
add_executable(ilmr-run ilmr_run.cpp)
target_link_libraries(ilmr-run PRIVATE ilmr_run_session ilmr_live_host CLI11::CLI11 fmt::fmt)
