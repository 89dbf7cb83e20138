# vm/: the cooperative scheduler that runs lowered Programs (bytecode/program.h)
# as fibers, the command interface the runtime implements, and the trace.
# ilmr_vm needs only the instruction set (ilmr_isa: bytecode/program.h,
# opcodes.h) and the grammar tables below it: it knows no
# frontend (the live interpreter, which compiles text, is tools/live).
add_library(ilmr_vm STATIC vm.cpp vm_fibers.cpp vm_commands.cpp vm_control.cpp dispatch.cpp command.cpp
                           trace.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(ilmr_vm PUBLIC ilmr_isa PRIVATE nlohmann_json::nlohmann_json)
