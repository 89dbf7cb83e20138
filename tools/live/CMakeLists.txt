# tools/live/: the live interpreter. LiveSession turns lines of text into a
# growing, running program through the compile pipeline (bytecode/compile.h)
# and LowerAppend; the REPL (`ilmr-run --live`) and the planner link
# (`ilmr-run --listen`) feed it. It sits above frontend, bytecode and vm,
# which is why it is a tool library and not part of vm/.
add_library(ilmr_live STATIC live_session.cpp)
target_link_libraries(ilmr_live PUBLIC ilmr_vm ilmr_bytecode ilmr_frontend ilmr_model PRIVATE fmt::fmt)
target_include_directories(ilmr_live PUBLIC ${PROJECT_SOURCE_DIR})
