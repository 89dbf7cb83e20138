# Tests of vm/: the scheduler's rules (one test per rule of ILMR-NOTES.md),
# the command interface with scripted doubles, the trace and golden traces
# (tests/vm/golden/*.trace; ILMR_UPDATE_GOLDEN=1 rewrites them).
if(TARGET ilmr_live)
  ilmr_add_test_suite(vm ilmr_vm ilmr_live)
  if(TARGET vm_tests)
    target_compile_definitions(vm_tests PRIVATE ILMR_HAVE_LIVE=1)
  endif()
else()
  ilmr_add_test_suite(vm ilmr_vm)
endif()
