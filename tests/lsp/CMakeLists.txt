# The language server's tests. lsp_tests: GoogleTest, the server in process
# (positions, framing, every request, bad input). The real clients, each
# starting the ilmr-lsp binary:
#   lsp_npm_ci    installs the Node client packages from the committed
#                 lockfile (npm ci) into the build tree: a fixture;
#   lsp_client    a session through vscode-languageserver-protocol under
#                 node:test, and raw-protocol abuse (session.test.js,
#                 robustness.test.js);
#   lsp_grammar   the VS Code extension's TextMate grammar through
#                 vscode-tmgrammar-test;
#   lsp_nvim      Neovim headless with tools/lsp/nvim/ilmr.lua.
# scripts/install-deps.sh installs node, npm and neovim.
ilmr_add_test_suite(lsp ilmr_lsp)
if(TARGET lsp_tests)
  target_compile_definitions(lsp_tests PRIVATE ILMR_DATA_DIR="${ILMR_DATA_DIR}")
  add_dependencies(lsp_tests ilmr-lsp)
endif()

ilmr_node_fixture(lsp "the LSP client and grammar tests")
if(lsp_node_dir)
  ilmr_add_node_test(NAME lsp_client FIXTURE lsp TIMEOUT 180 LABELS slow
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/node"
    ENVIRONMENT "ILMR_LSP=$<TARGET_FILE:ilmr-lsp>;NODE_PATH=${lsp_node_dir}/node_modules;ILMR_DATA_DIR=${ILMR_DATA_DIR}"
    COMMAND "${ILMR_NODE}" --test --test-reporter=spec
            "${CMAKE_CURRENT_SOURCE_DIR}/node/session.test.js"
            "${CMAKE_CURRENT_SOURCE_DIR}/node/robustness.test.js")

  set(vscode_dir "${PROJECT_SOURCE_DIR}/tools/lsp/vscode")
  ilmr_add_node_test(NAME lsp_grammar FIXTURE lsp TIMEOUT 120 WORKING_DIRECTORY "${vscode_dir}"
    COMMAND "${ILMR_NODE}" "${lsp_node_dir}/node_modules/vscode-tmgrammar-test/dist/unit.js"
            -g "${vscode_dir}/syntaxes/ilmr.tmLanguage.json" "${vscode_dir}/tests/*.ilmr")
endif()

find_program(ILMR_NVIM nvim)
if(ILMR_NVIM)
  add_test(NAME lsp_nvim
           COMMAND "${ILMR_NVIM}" --headless --clean -n
                   -c "luafile ${CMAKE_CURRENT_SOURCE_DIR}/nvim/diagnostics_test.lua"
           WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/nvim")
  set_tests_properties(lsp_nvim PROPERTIES TIMEOUT 60
    ENVIRONMENT "ILMR_LSP=$<TARGET_FILE:ilmr-lsp>;ILMR_NVIM_CONFIG=${PROJECT_SOURCE_DIR}/tools/lsp/nvim/ilmr.lua"
    PASS_REGULAR_EXPRESSION "lsp_nvim: ok")
else()
  message(WARNING "nvim not found: the Neovim client test is not registered; run scripts/install-deps.sh")
endif()
