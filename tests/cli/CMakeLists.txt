# End-to-end tests of the ilmrc command line: exit codes, output forms, and
# every grammar example through the real binary.
ilmr_add_test_suite(cli ilmr_driver)
if(TARGET cli_tests)
  add_dependencies(cli_tests ilmrc)
endif()
