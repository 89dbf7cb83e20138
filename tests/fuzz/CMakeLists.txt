# tests/fuzz/: coverage-guided fuzz targets (libFuzzer), built only with
# -DILMR_FUZZ=ON, never in the default build. scripts/fuzz.sh TARGET SECONDS
# configures build-fuzz/ with clang and runs one; docs/RELIABILITY.md has
# what each target checks and the figures of the runs made.
#   compile  source → parse → check → lower → verify → image round trip
#   image    bytes (resealed) → ReadImage → Verify → 100 ticks on the simulator
#   model    ROBO.INI text → ParseRobotModel → canonical form round trip
#   world    world text → ParseWorld → a simulator step
#   run      source → compile → 400 ticks on the simulator
# With clang each target links libFuzzer (-fsanitize=fuzzer); with another
# compiler it links replay_main.cpp, which runs the files it is given once.
if(NOT ILMR_FUZZ)
  return()
endif()
foreach(target compile image model world run)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE ilmr_commands ilmr_sim ilmr_bytecode)
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR})
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(fuzz_${target} PRIVATE replay_main.cpp)
  endif()
endforeach()
