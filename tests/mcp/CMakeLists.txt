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
ilmr_add_test_suite(mcp ilmr_mcp)
if(TARGET mcp_tests)
  add_dependencies(mcp_tests ilmr-mcp ilmr-run)
  target_compile_definitions(mcp_tests PRIVATE ILMR_MCP_BIN="$<TARGET_FILE:ilmr-mcp>"
                                               ILMR_RUN_BIN="$<TARGET_FILE:ilmr-run>")
endif()

find_program(ILMR_NODE node)
find_program(ILMR_NPM npm)
set(mcp_node_dir "${CMAKE_CURRENT_BINARY_DIR}/node")
if(ILMR_NODE AND ILMR_NPM)
  configure_file(node/package.json "${mcp_node_dir}/package.json" COPYONLY)
  configure_file(node/package-lock.json "${mcp_node_dir}/package-lock.json" COPYONLY)
  add_test(NAME mcp_npm_ci
           COMMAND "${ILMR_NPM}" ci --no-audit --no-fund --loglevel=error
           WORKING_DIRECTORY "${mcp_node_dir}")
  set_tests_properties(mcp_npm_ci PROPERTIES FIXTURES_SETUP mcp_node TIMEOUT 300)

  add_test(NAME mcp_sdk_client
           COMMAND "${ILMR_NODE}" --test --test-reporter=spec
                   "${CMAKE_CURRENT_SOURCE_DIR}/node/client.test.js"
           WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/node")
  set_tests_properties(mcp_sdk_client PROPERTIES FIXTURES_REQUIRED mcp_node TIMEOUT 180
    ENVIRONMENT "ILMR_MCP=$<TARGET_FILE:ilmr-mcp>;ILMR_SOURCE_DIR=${PROJECT_SOURCE_DIR};NODE_PATH=${mcp_node_dir}/node_modules")

  add_test(NAME mcp_conformance
           COMMAND "${ILMR_NODE}" "${CMAKE_CURRENT_SOURCE_DIR}/node/conformance.js"
           WORKING_DIRECTORY "${mcp_node_dir}")
  set_tests_properties(mcp_conformance PROPERTIES FIXTURES_REQUIRED mcp_node TIMEOUT 240
    ENVIRONMENT "ILMR_MCP=$<TARGET_FILE:ilmr-mcp>;MCP_BASELINE=${CMAKE_CURRENT_SOURCE_DIR}/node/conformance-baseline.yml;MCP_NODE_MODULES=${mcp_node_dir}/node_modules")
else()
  message(WARNING "node/npm not found: the MCP client tests are not registered; "
                  "run scripts/install-deps.sh")
endif()
