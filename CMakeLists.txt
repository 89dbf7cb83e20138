# ILMR toolchain: the Intermediate Language for Mobile Robots.
# Each folder is one layer with its own CMakeLists.txt; layers only reach down.
# The link graph (A <- B: B links A):
#   ilmr_lang (grammar/: tables, pose and geometry, limits)
#     <- ilmr_model (model/: robot model) <- ilmr_hal (hal/: the HAL interface)
#     <- ilmr_syntax, ilmr_frontend (frontend/: lexer, parser, checker; + model)
#     <- ilmr_isa (bytecode/: opcode table, Program) <- ilmr_bytecode (lowering,
#        images, verifier, disassembler, compile; + frontend)
#   ilmr_isa <- ilmr_vm (vm/: scheduler, command interface; no frontend)
#   ilmr_model <- ilmr_runtime (runtime/: motion, planner, avoidance: pure math)
#   ilmr_vm + ilmr_runtime + ilmr_hal <- ilmr_commands (runtime/commands/: the
#     commands; they reach the robot only through the HAL)
#   ilmr_hal <- ilmr_sim (simulator/: one HAL implementation), ilmr_ros2 (ros2/: another)
#   ilmr_commands + ilmr_sim <- ilmr_host (host/: RobotStack, the one stack and
#     tick every way in drives; its pacer) <- ilmr_host_ros2 (+ ilmr_ros2)
#   everything <- tools/ (ilmrc, ilmr-run, ilmr-lsp, ilmr-mcp), docs/gen, tests, bench.
# All dependencies come from Debian packages through find_package; nothing is
# downloaded at build time.
cmake_minimum_required(VERSION 3.25)
project(ilmr VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ILMR_WERROR "Treat warnings as errors" OFF)
option(ILMR_SANITIZE
       "Build with AddressSanitizer and UBSan (with float-divide-by-zero); any finding aborts" OFF)
option(ILMR_BUILD_TESTS "Build the test suite" ON)
option(ILMR_FUZZ "Build the fuzz targets of tests/fuzz (libFuzzer with clang; scripts/fuzz.sh)" OFF)
option(ILMR_BUILD_BENCH "Build the benchmarks" ON)

# A compiler cache, when the machine has one, makes rebuilds in several
# checkouts (worktrees) of the same tree cheap; CI works without it.
find_program(ILMR_CCACHE ccache)
if(ILMR_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${ILMR_CCACHE}")
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(ILMR_WERROR)
  add_compile_options(-Werror)
endif()
# No recovery: undefined behaviour stops the program (and fails its test)
# instead of printing and carrying on. scripts/test.sh --sanitize uses this.
if(ILMR_SANITIZE)
  set(ILMR_SANITIZERS -fsanitize=address,undefined,float-divide-by-zero -fno-sanitize-recover=all)
  add_compile_options(${ILMR_SANITIZERS} -fno-omit-frame-pointer)
  add_link_options(${ILMR_SANITIZERS})
endif()

# The fuzz build instruments every library for coverage and runs it under
# ASan + UBSan; the targets link libFuzzer (tests/fuzz/CMakeLists.txt).
if(ILMR_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined,float-divide-by-zero
                      -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-divide-by-zero)
endif()

find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Where the bundled data lives (robot models, worlds, skills, examples), so
# tools run from the build tree find it without installation.
set(ILMR_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

add_subdirectory(grammar)
add_subdirectory(model)
add_subdirectory(hal)
add_subdirectory(frontend)
add_subdirectory(bytecode)
add_subdirectory(vm)
add_subdirectory(runtime)
add_subdirectory(simulator)
add_subdirectory(ros2)
add_subdirectory(runtime/commands)
add_subdirectory(host)
add_subdirectory(tools)
add_subdirectory(docs/gen)

if(ILMR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
elseif(ILMR_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(ILMR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
