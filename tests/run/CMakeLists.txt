# End-to-end tests of ilmr-run: the run session as a library (reports,
# determinism) and the real binary (exit codes, output files).
ilmr_add_test_suite(run ilmr_run_session)
if(TARGET run_tests)
  add_dependencies(run_tests ilmr-run)
endif()
