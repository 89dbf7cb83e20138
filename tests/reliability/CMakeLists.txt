# Issue 10's bad inputs (docs/RELIABILITY.md lists each case and its test):
# each defect's reproducer as a regression test, through the libraries and
# through the real ilmrc and ilmr-run binaries.
ilmr_add_test_suite(reliability ilmr_run_session
  SLOW FaultInjection.ASpinningLoopIsHaltedAsARunawayWhileTheRobotDrivesOn
       FaultInjection.AFaultyScannerStopsTheRobotShortOfTheWallOnEverySeed
  REALTIME Journal.ACrashedRunIsKeptAsTheCrashRecordAndNothingOfItResumes
           Journal.AnInterruptedRunStopsWritesItsReportAndEndsItsJournal)
if(TARGET reliability_tests)
  add_dependencies(reliability_tests ilmrc ilmr-run)
  # worlds_fail_closed_test: ilmr-sim-node refuses a bad world as ilmr-run does.
  if(TARGET ilmr-sim-node)
    add_dependencies(reliability_tests ilmr-sim-node)
  endif()
endif()
