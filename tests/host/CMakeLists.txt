# tests/host/: the host's RobotStack (one test per rule of its tick, through
# the simulator), its controlled stop and its pacer.
ilmr_add_test_suite(host ilmr_host ilmr_bytecode REALTIME Pacer.*)
target_include_directories(host_tests PRIVATE ${PROJECT_SOURCE_DIR})
