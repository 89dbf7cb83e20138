# Tests of the helpers the suites share (tests/common/*.h): the temporary
# folder every test writes into.
ilmr_add_test_suite(common)
if(TARGET common_tests)
  target_include_directories(common_tests PRIVATE ${PROJECT_SOURCE_DIR})
endif()
