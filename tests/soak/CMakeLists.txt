# The obstacle-course soak (issue 10 deliverable 4, docs/RELIABILITY.md):
# ilmr_soak runs tests/soak/course.ilmr in the bundled `course` world on N
# seeds through ilmr-run's code path and prints collisions, completions,
# stalls, failures and the worst clearance, with the command that replays
# each failed seed. `cmake --build build --target soak` runs the 200 seeds
# (not part of the default suite); ctest runs a 20-seed smoke (soak.smoke).
add_executable(ilmr_soak soak.cpp)
target_link_libraries(ilmr_soak PRIVATE ilmr_run_session CLI11::CLI11 fmt::fmt)
target_compile_definitions(ilmr_soak PRIVATE ILMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME soak.smoke COMMAND ilmr_soak --seeds 20 --check --check-people)
set_tests_properties(soak.smoke PROPERTIES TIMEOUT 300 LABELS slow)
add_custom_target(soak COMMAND nice -n 19 $<TARGET_FILE:ilmr_soak> --seeds 200
                  DEPENDS ilmr_soak USES_TERMINAL
                  COMMENT "obstacle-course soak: 200 seeds")
