# vm/: the cooperative scheduler that runs lowered Programs (bytecode/program.h)
# as fibers, the command interface the runtime implements, and the trace.
# ilmr_vm needs only the ISA headers and the grammar tables: it knows no
# frontend (the live interpreter, which compiles text, is tools/live).
add_library(ilmr_vm STATIC vm.cpp dispatch.cpp command.cpp trace.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(ilmr_vm PUBLIC ilmr_lang PRIVATE nlohmann_json::nlohmann_json)
