# bytecode/: the instruction set (opcodes.def, opcodes.h, program.h), the
# lowering from the checked AST (lower), program images (image), the verifier
# (verify), the disassembler (disasm) and the compile-a-file convenience the
# CLI calls.
#
# ilmr_isa is the instruction set alone: the opcode table, the Program
# structs and their small helpers (program.cpp), and which variables a
# program reads (reads.cpp). The VM links only this
# (it runs Programs; it knows no frontend). ilmr_bytecode adds everything
# that reads text or the checked AST: it depends on frontend/ and
# model/robot_model.
add_library(ilmr_isa STATIC program.cpp reads.cpp)
target_link_libraries(ilmr_isa PUBLIC ilmr_lang)

file(GLOB ILMR_BYTECODE_SOURCES CONFIGURE_DEPENDS *.cpp)
list(REMOVE_ITEM ILMR_BYTECODE_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/program.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/reads.cpp")
add_library(ilmr_bytecode STATIC ${ILMR_BYTECODE_SOURCES})
target_link_libraries(ilmr_bytecode PUBLIC ilmr_isa ilmr_frontend)
