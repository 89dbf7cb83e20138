# Tests of vm/: the scheduler's rules (one test per rule of ILMR-NOTES.md),
# the command interface with scripted doubles, the trace and golden traces
# (tests/vm/golden/*.trace; ILMR_UPDATE_GOLDEN=1 rewrites them).
ilmr_add_test_suite(vm ilmr_vm ilmr_bytecode)
