# tests/rpc/: the JSON-RPC 2.0 module (tools/rpc): the code table, the
# builders, Validate's rules one by one for each dialect, addresses, and
# sockets over a Unix socket in a TempDir and loopback TCP (each bounded by
# a poll timeout; nothing is left in /tmp).
ilmr_add_test_suite(rpc ilmr_rpc NETWORK Socket.*)
if(TARGET rpc_tests)
  target_include_directories(rpc_tests PRIVATE ${PROJECT_SOURCE_DIR})
endif()
