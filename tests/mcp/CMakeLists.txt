# ilmr-mcp's tests. mcp_tests: GoogleTest, the server in process (every
# tool, resource and the prompt, the limits, live sessions and their safety
# stops) and the binary over stdio and Streamable HTTP on 127.0.0.1. The
# real clients, each starting the ilmr-mcp binary:
#   mcp_npm_ci        installs the Node packages from the committed lockfile
#                     (npm ci) into the build tree: a fixture;
#   mcp_sdk_client    the official TypeScript SDK (@modelcontextprotocol/sdk)
#                     under node:test, over stdio and over HTTP (client.test.js);
#   mcp_conformance   the MCP conformance suite's server scenarios
#                     (@modelcontextprotocol/conformance 0.1.13: later ones need Node 22) against
#                     `ilmr-mcp --http` on loopback, with the expected failures
#                     of conformance-baseline.yml (docs/MCP.md says why each).
# scripts/install-deps.sh installs node and npm.
# Live sessions drive in real time; Attach reaches an ilmr-run --listen
# over a Unix socket and loopback TCP.
ilmr_add_test_suite(mcp ilmr_mcp
  SLOW Live.FedLinesDriveTheRobotWhileItRuns Live.StopHaltsTheRobotAndContResumesIt
       Silence.ASilentAgentsRobotIsBroughtToAControlledStop
  REALTIME Live.* Silence.* TimeLimit.* Attach.TheRobotOfAnIlmrRunListen*
  NETWORK Attach.*)
if(TARGET mcp_tests)
  add_dependencies(mcp_tests ilmr-mcp ilmr-run)
  target_compile_definitions(mcp_tests PRIVATE ILMR_MCP_BIN="$<TARGET_FILE:ilmr-mcp>"
                                               ILMR_RUN_BIN="$<TARGET_FILE:ilmr-run>")
endif()

ilmr_node_fixture(mcp "the MCP client tests")
if(mcp_node_dir)
  ilmr_add_node_test(NAME mcp_sdk_client FIXTURE mcp TIMEOUT 180 LABELS slow realtime network
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/node"
    ENVIRONMENT "ILMR_MCP=$<TARGET_FILE:ilmr-mcp>;ILMR_SOURCE_DIR=${PROJECT_SOURCE_DIR};NODE_PATH=${mcp_node_dir}/node_modules"
    COMMAND "${ILMR_NODE}" --test --test-reporter=spec
            "${CMAKE_CURRENT_SOURCE_DIR}/node/client.test.js")

  ilmr_add_node_test(NAME mcp_conformance FIXTURE mcp TIMEOUT 240 LABELS slow network
    WORKING_DIRECTORY "${mcp_node_dir}"
    ENVIRONMENT "ILMR_MCP=$<TARGET_FILE:ilmr-mcp>;MCP_BASELINE=${CMAKE_CURRENT_SOURCE_DIR}/node/conformance-baseline.yml;MCP_NODE_MODULES=${mcp_node_dir}/node_modules"
    COMMAND "${ILMR_NODE}" "${CMAKE_CURRENT_SOURCE_DIR}/node/conformance.js")
endif()
