# bench/experiments/: ilmr-experiments measures the seed's Test 1 (Table 10),
# Test 5 (linking) and Test 3 (followwall, Table 12) through ilmr-run's code
# path (compiled task on the host's RobotStack over the simulator),
# with a regulated pure-pursuit reference tracker beside ours, and Tests 2,
# 4, 6 and 7 as the bundled examples in ilmr-run's session. Results:
# README.md here.
if(TARGET ilmr_host AND TARGET ilmr_run_session)
  add_executable(ilmr-experiments experiments.cpp)
  target_compile_features(ilmr-experiments PRIVATE cxx_std_20)
  target_include_directories(ilmr-experiments PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(ilmr-experiments PRIVATE ilmr_host ilmr_bytecode ilmr_run_session CLI11::CLI11 fmt::fmt)
  target_compile_definitions(ilmr-experiments PRIVATE ILMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
else()
  message(STATUS "ilmr-experiments skipped: needs ilmr_host and ilmr_run_session")
endif()
