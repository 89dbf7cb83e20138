# tools/rpc/: JSON-RPC 2.0 for every ILMR server and client (the planner
# link, ilmr-lsp, ilmr-mcp): the error codes (codes.def), the message
# builders and validation (rpc.h), unix:/tcp: addresses and non-blocking
# sockets (socket.h), and the RPC limits (limits.h). JSON through
# nlohmann-json.
find_package(nlohmann_json 3 REQUIRED)

add_library(ilmr_rpc STATIC rpc.cpp socket.cpp)
target_link_libraries(ilmr_rpc PUBLIC nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
target_include_directories(ilmr_rpc PUBLIC ${PROJECT_SOURCE_DIR})
