# frontend/: text to checked AST. Lexer and recursive-descent parser
# (ilmr_syntax: tokens, AST, partial trees for broken files) and the static
# checker with skill resolution (ilmr_frontend). Depends on grammar/ (tables)
# and model/robot_model (ranges); knows nothing of bytecode, vm or runtime.
file(GLOB ILMR_SYNTAX_SOURCES CONFIGURE_DEPENDS lexer*.cpp parser*.cpp ast*.cpp)
add_library(ilmr_syntax STATIC ${ILMR_SYNTAX_SOURCES})
target_link_libraries(ilmr_syntax PUBLIC ilmr_lang)

file(GLOB ILMR_CHECK_SOURCES CONFIGURE_DEPENDS checker*.cpp skills*.cpp)
add_library(ilmr_frontend STATIC ${ILMR_CHECK_SOURCES})
target_link_libraries(ilmr_frontend PUBLIC ilmr_syntax ilmr_model)
