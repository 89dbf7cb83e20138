# BAD-INPUTS T-11: every allocation failing in turn (a binary of its own: it
# replaces the global operator new).
ilmr_add_test_suite(oom ilmr_run_session
  SLOW OutOfMemory.ARunThatRunsOutOfMemoryStopsTheRobotAndSaysSo)
