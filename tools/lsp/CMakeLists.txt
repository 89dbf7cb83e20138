# tools/lsp/: ilmr-lsp, the language server (LSP 3.17 over stdio), and the
# editor support around it (vscode/: extension and TextMate grammar; nvim/:
# a Neovim configuration). ilmr_lsp is the server as a library so tests and
# the benchmark drive it in process. It checks through the compile pipeline's
# ParseAndCheck (bytecode/compile.h); JSON goes through nlohmann-json.
find_package(nlohmann_json 3 REQUIRED)

add_library(ilmr_lsp STATIC analysis.cpp assist.cpp catalog_text.cpp diagnostics.cpp
                            document.cpp navigation.cpp server.cpp textmate.cpp transport.cpp
                            uri.cpp workspace.cpp)
target_link_libraries(ilmr_lsp PUBLIC ilmr_bytecode ilmr_rpc nlohmann_json::nlohmann_json)
target_compile_definitions(ilmr_lsp PUBLIC ILMR_LSP_VERSION="${PROJECT_VERSION}")

add_executable(ilmr-lsp main.cpp)
target_link_libraries(ilmr-lsp PRIVATE ilmr_lsp ilmr_driver CLI11::CLI11)

add_executable(ilmr-tmgrammar tmgrammar_main.cpp)
target_link_libraries(ilmr-tmgrammar PRIVATE ilmr_lsp)
