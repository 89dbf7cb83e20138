# tools/: the user-facing programs. ilmrc (check, ast, compile, disasm task
# files) and, with the simulator, ilmr-run; live/ is the live interpreter
# library ilmr-run's --live and --listen use; lsp/ is ilmr-lsp, the language
# server, with the editor support; mcp/ is ilmr-mcp, the Model Context
# Protocol server for agents; rpc/ is the JSON-RPC 2.0 module the three
# servers share. They sit on top of every layer.
add_library(ilmr_driver STATIC ilmrc_driver.cpp)
target_link_libraries(ilmr_driver PUBLIC ilmr_bytecode)
target_compile_definitions(ilmr_driver PRIVATE ILMR_DATA_DIR="${ILMR_DATA_DIR}")

add_executable(ilmrc ilmrc.cpp ilmrc_image.cpp)
target_link_libraries(ilmrc PRIVATE ilmr_driver ilmr_bytecode CLI11::CLI11)
add_subdirectory(rpc)
add_subdirectory(live)
add_subdirectory(lsp)
add_subdirectory(run)
add_subdirectory(mcp)
add_subdirectory(sim_node)
