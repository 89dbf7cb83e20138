# vm/: the cooperative scheduler that runs lowered Programs (bytecode/program.h)
# as fibers, the command interface the runtime implements, and the trace.
# ilmr_vm needs only the ISA headers and the grammar tables; ilmr_live (the
# incremental LiveSession) adds the frontend and the lowering on top.
add_library(ilmr_vm STATIC vm.cpp dispatch.cpp command.cpp trace.cpp)
target_link_libraries(ilmr_vm PUBLIC ilmr_lang)

if(TARGET ilmr_bytecode AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/live.cpp")
  add_library(ilmr_live STATIC live.cpp)
  target_link_libraries(ilmr_live PUBLIC ilmr_vm ilmr_bytecode ilmr_frontend ilmr_model)
endif()
