# bench/: Google Benchmark figures of the VM (bench/README.md records them
# with the commands that reproduce them). Not run by ctest.
add_executable(ilmr_vm_bench vm_bench.cpp)
target_link_libraries(ilmr_vm_bench PRIVATE ilmr_vm ilmr_bytecode benchmark::benchmark)
if(TARGET ilmr_live)
  target_link_libraries(ilmr_vm_bench PRIVATE ilmr_live)
  target_compile_definitions(ilmr_vm_bench PRIVATE ILMR_HAVE_LIVE=1)
endif()
find_library(LUA54 lua5.4)
if(LUA54 AND EXISTS /usr/include/lua5.4/lua.h)
  target_include_directories(ilmr_vm_bench PRIVATE /usr/include/lua5.4)
  target_link_libraries(ilmr_vm_bench PRIVATE ${LUA54})
  target_compile_definitions(ilmr_vm_bench PRIVATE ILMR_HAVE_LUA=1)
endif()

# Latency: a variable's change to the started command, and the real-time
# loop's tick lateness beside the OS timer's (bench/latency_bench.cpp).
if(TARGET ilmr-run AND TARGET ilmr_host)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(ilmr_latency_bench latency_bench.cpp)
  target_link_libraries(ilmr_latency_bench PRIVATE ilmr_vm ilmr_bytecode ilmr_host
                                                   benchmark::benchmark nlohmann_json::nlohmann_json)
  target_compile_definitions(ilmr_latency_bench PRIVATE ILMR_RUN_PATH="$<TARGET_FILE:ilmr-run>")
  add_dependencies(ilmr_latency_bench ilmr-run)
endif()

# The simulator: a scan through the segment index beside brute force, and
# simulated seconds per CPU second in the office world.
if(TARGET ilmr_sim)
  add_executable(ilmr_sim_bench sim_bench.cpp)
  target_link_libraries(ilmr_sim_bench PRIVATE ilmr_sim benchmark::benchmark)
endif()

# Instruction counts under callgrind (bench/callgrind.sh runs it).
if(EXISTS /usr/include/valgrind/callgrind.h)
  add_executable(ilmr_icount icount.cpp)
  target_link_libraries(ilmr_icount PRIVATE ilmr_vm ilmr_bytecode)
  if(TARGET ilmr_live)
    target_link_libraries(ilmr_icount PRIVATE ilmr_live)
    target_compile_definitions(ilmr_icount PRIVATE ILMR_HAVE_LIVE=1)
  endif()
  if(TARGET ilmr_sim)
    target_link_libraries(ilmr_icount PRIVATE ilmr_sim)
    target_compile_definitions(ilmr_icount PRIVATE ILMR_HAVE_SIM=1)
  endif()
  if(LUA54 AND EXISTS /usr/include/lua5.4/lua.h)
    target_include_directories(ilmr_icount PRIVATE /usr/include/lua5.4)
    target_link_libraries(ilmr_icount PRIVATE ${LUA54})
    target_compile_definitions(ilmr_icount PRIVATE ILMR_HAVE_LUA=1)
  endif()
endif()

# The planner link end to end: a real `ilmr-run --listen` and a socket client.
if(TARGET ilmr-run)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(ilmr_live_bench live_bench.cpp)
  target_link_libraries(ilmr_live_bench PRIVATE benchmark::benchmark nlohmann_json::nlohmann_json)
  target_compile_definitions(ilmr_live_bench PRIVATE ILMR_RUN_PATH="$<TARGET_FILE:ilmr-run>")
  add_dependencies(ilmr_live_bench ilmr-run)
endif()

# Whole processes: ilmr-run on bench/tasks/loop.ilmr beside lua5.4 -e.
find_program(LUA54_EXE lua5.4)
if(TARGET ilmr-run AND LUA54_EXE)
  add_executable(ilmr_process_bench process_bench.cpp)
  target_link_libraries(ilmr_process_bench PRIVATE benchmark::benchmark)
  target_compile_definitions(
    ilmr_process_bench PRIVATE ILMR_RUN_PATH="$<TARGET_FILE:ilmr-run>" LUA54_PATH="${LUA54_EXE}"
                               ILMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(ilmr_process_bench ilmr-run)
endif()

# The seed-experiment reproductions live beside the VM benchmarks.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/experiments/CMakeLists.txt")
  add_subdirectory(experiments)
endif()

# The language server's latency (diagnostics after a one-character edit).
if(TARGET ilmr_lsp)
  add_executable(ilmr_lsp_bench lsp_bench.cpp)
  target_link_libraries(ilmr_lsp_bench PRIVATE ilmr_lsp benchmark::benchmark)
  target_compile_definitions(ilmr_lsp_bench PRIVATE ILMR_DATA_DIR="${ILMR_DATA_DIR}")
endif()

# Planner-generated scale (BAD-INPUTS S-12): the compile pipeline on tasks
# of 4,096 to 1,048,576 statements, its complexity fitted.
add_executable(ilmr_compile_bench compile_bench.cpp)
target_link_libraries(ilmr_compile_bench PRIVATE ilmr_bytecode benchmark::benchmark)
