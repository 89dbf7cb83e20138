# tests/fuzz/: coverage-guided fuzz targets (libFuzzer), built only with
# -DILMR_FUZZ=ON, never in the default build. scripts/fuzz.sh TARGET SECONDS
# configures build-fuzz/ with clang and runs one; docs/RELIABILITY.md has
# what each target checks and the figures of the runs made.
#   compile  source → parse → check → lower → verify → image round trip
#   image    bytes (resealed) → ReadImage → Verify → 100 ticks on the simulator
#   model    ROBO.INI text → ParseRobotModel → canonical form round trip
#   world    world text → ParseWorld → a simulator step
#   run      source → compile → 400 ticks on the simulator
#   link     planner-link bytes (ilmr-run --listen) over a Unix socket → a live robot
#   lsp      editor messages (LSP frames or bodies) → ilmr-lsp's server
#   mcp      agent lines (JSON-RPC) → ilmr-mcp's server
#   journal  bytes at ilmr-run --journal FILE → RunJournal::Read, Begin, End
# With clang each target links libFuzzer (-fsanitize=fuzzer); with another
# compiler it links replay_main.cpp, which runs the files it is given once.
if(NOT ILMR_FUZZ)
  return()
endif()
# ilmr_add_fuzz_target(NAME LIBS...): fuzz_NAME from fuzz_NAME.cpp.
function(ilmr_add_fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} ilmr_host ilmr_bytecode)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(fuzz_${name} PRIVATE replay_main.cpp)
  endif()
endfunction()

foreach(target compile image model world run)
  ilmr_add_fuzz_target(${target})
endforeach()
# The message targets link the tool library they fuzz.
ilmr_add_fuzz_target(link ilmr_live_host)
ilmr_add_fuzz_target(journal ilmr_run_session)
ilmr_add_fuzz_target(lsp ilmr_lsp ilmr_driver)
if(TARGET ilmr_mcp)
  ilmr_add_fuzz_target(mcp ilmr_mcp ilmr_driver)
endif()
