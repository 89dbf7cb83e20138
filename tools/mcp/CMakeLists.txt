# tools/mcp/: ilmr-mcp, the Model Context Protocol server (docs/MCP.md).
# ilmr_mcp is the server as a library (protocol core, tools, resources, the
# prompt, live sessions, transports) so tests/mcp drives it in process; the
# binary is main.cpp. Checking goes through the compile pipeline
# (bytecode/compile.h), simulation through ilmr-run's run session, live
# sessions through tools/live's LiveRobot and planner link. JSON through
# nlohmann-json; Streamable HTTP through Debian's cpp-httplib.
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(ilmr_mcp STATIC server.cpp tools.cpp content.cpp live.cpp transports.cpp)
target_link_libraries(ilmr_mcp PUBLIC ilmr_rpc ilmr_live_host ilmr_run_session ilmr_driver
                                      nlohmann_json::nlohmann_json PkgConfig::HTTPLIB
                               PRIVATE fmt::fmt)
target_include_directories(ilmr_mcp PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(ilmr_mcp PUBLIC ILMR_MCP_VERSION="${PROJECT_VERSION}")

add_executable(ilmr-mcp main.cpp)
target_link_libraries(ilmr-mcp PRIVATE ilmr_mcp CLI11::CLI11 fmt::fmt)
