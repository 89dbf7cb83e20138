# bench/experiments/: ilmr-experiments reproduces the seed's Test 1 (Table 10,
# turn(d=90,c=…) on moro and workpartner) and Test 5 (linking) with the
# runtime's planner and position controller driving the simulator's vehicle
# kinematics (pure StepVehicle: no world). Results: README.md here.
if(TARGET ilmr_sim AND TARGET ilmr_runtime)
  add_executable(ilmr-experiments experiments.cpp)
  target_compile_features(ilmr-experiments PRIVATE cxx_std_20)
  target_link_libraries(ilmr-experiments PRIVATE ilmr_runtime ilmr_sim ilmr_model CLI11::CLI11
                                                 fmt::fmt)
else()
  message(STATUS "ilmr-experiments skipped: needs ilmr_runtime and ilmr_sim")
endif()
