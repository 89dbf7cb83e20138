# Tests of tools/live: the live interpreter's engine (LiveSession) with the
# VM tests' scripted command doubles (tests/vm/fakes.h).
ilmr_add_test_suite(live ilmr_live)
