# End-to-end tests of ilmr-run: the run session as a library (reports,
# determinism) and the real binary (exit codes, output files).
ilmr_add_test_suite(run ilmr_run_session
  SLOW SeedExamples.Figure20BringsTwoBoxesAndWatchesTheBattery
       SeedExamples.Figure20sReverseTurnOutOfTheDoorTouchesNoJamb
  REALTIME RealtimeLoop.*)
if(TARGET run_tests)
  add_dependencies(run_tests ilmr-run)
endif()
# The seed examples' test reads the VM's JSON-lines trace.
find_package(nlohmann_json 3 REQUIRED)
if(TARGET run_tests)
  target_link_libraries(run_tests PRIVATE nlohmann_json::nlohmann_json)
endif()
