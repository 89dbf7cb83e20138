# bytecode/: the instruction set (opcodes.def, program.h), the lowering from
# the checked AST (lower), program images (image), the verifier (verify), the
# disassembler (disasm) and the compile-a-file convenience the CLI calls.
# Depends on frontend/ (checked AST) and hal/robot_model; knows no vm.
file(GLOB ILMR_BYTECODE_SOURCES CONFIGURE_DEPENDS *.cpp)
add_library(ilmr_bytecode STATIC ${ILMR_BYTECODE_SOURCES})
target_link_libraries(ilmr_bytecode PUBLIC ilmr_frontend)
