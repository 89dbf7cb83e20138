ilmr_add_test_suite(commands ilmr_host ilmr_bytecode)
target_include_directories(commands_tests PRIVATE ${PROJECT_SOURCE_DIR})
