# tests/: GoogleTest suites through ctest, one folder per layer. Each folder's
# *_test.cpp files build into one executable named after the folder and link
# only the libraries that folder's CMakeLists.txt names. gtest_discover_tests
# registers every TEST with ctest, named Suite.Test; a parameterised test is
# Prefix/Suite.Test/NAME, NAME from its INSTANTIATE_TEST_SUITE_P's name
# generator (NO_PRETTY_VALUES: the parameter's printed bytes never enter a
# name, so `ctest --rerun-failed` can find the test again).
#
# Labels. Every test runs in the default suite (bash scripts/test.sh); three
# labels say what a test costs or needs, so a run can leave it out:
#   slow      more than ~2 s under `ctest -j2` (measured; the bulk of the
#             suite's time): `ctest -LE slow` is the quick inner loop
#   realtime  paces to the wall clock (--realtime, live sessions, the
#             pacer, DDS): its time is not CPU time, a loaded machine can
#             make it late
#   network   opens sockets (Unix, loopback TCP/HTTP, DDS), a network
#             namespace, or the npm registry (the npm_ci fixtures)
# A test has any number of them. A folder names its tests' labels where it
# registers them: ilmr_add_test_suite's SLOW / REALTIME / NETWORK lists (or
# ilmr_label_tests for an executable registered otherwise) for discovered
# tests, set_tests_properties(... LABELS ...) for tests added by add_test.
# The lists hold gtest-style patterns (`Suite.Test`, `Suite.*`); a pattern
# that matches no discovered test is warned about by ctest. A label filter
# does not drop a fixture a selected test needs (ctest -LE network still
# runs lsp_npm_ci for lsp_grammar).
#
# Files. A test writes only into a folder of its own and removes it:
# tests/common/temp_dir.h (TempDir, mkdtemp under $TMPDIR or /tmp) in C++,
# fs.mkdtempSync + rmSync in Node, tempfile.TemporaryDirectory in Python.
# No test uses a fixed path in /tmp; a full run leaves nothing there.
include(GoogleTest)
set(ILMR_TEST_DATA "${PROJECT_SOURCE_DIR}")

# ilmr_label_tests(TARGET [SLOW pattern...] [REALTIME pattern...]
#                  [NETWORK pattern...]): labels the tests gtest_discover_tests
# found in TARGET. Their names exist only once the executable is built, so
# ctest sets the labels: this writes TARGET_labels.cmake (the patterns, then
# tests/label_tests.cmake, which matches them against TARGET_TESTS) as a
# TEST_INCLUDE_FILES entry of the folder, read after the discovered tests.
function(ilmr_label_tests target)
  cmake_parse_arguments(L "" "" "SLOW;REALTIME;NETWORK" ${ARGN})
  if(NOT L_SLOW AND NOT L_REALTIME AND NOT L_NETWORK)
    return()
  endif()
  set(text "set(_ilmr_target ${target})\n")
  foreach(kind SLOW REALTIME NETWORK)
    string(TOLOWER ${kind} label)
    string(APPEND text "set(_ilmr_${label}")
    foreach(pattern ${L_${kind}})
      string(APPEND text " [==[${pattern}]==]")
    endforeach()
    string(APPEND text ")\n")
  endforeach()
  string(APPEND text "include(\"${PROJECT_SOURCE_DIR}/tests/label_tests.cmake\")\n")
  set(file "${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake")
  file(WRITE "${file}" "${text}")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${file}")
endfunction()

# A GoogleTest case's time bound (s). Under the sanitizers a test runs 5-15
# times slower (the runaway-loop fault test: 14 s, 212 s under ASan on a
# loaded machine, past 300 s on a busier one).
if(ILMR_SANITIZE)
  set(ILMR_GTEST_TIMEOUT 1200)
else()
  set(ILMR_GTEST_TIMEOUT 300)
endif()

# ilmr_add_test_suite(NAME LIBS... [SLOW pattern...] [REALTIME pattern...]
#                     [NETWORK pattern...]): NAME_tests from
# tests/NAME/*_test.cpp, its tests labelled as ilmr_label_tests says.
function(ilmr_add_test_suite name)
  cmake_parse_arguments(S "" "" "SLOW;REALTIME;NETWORK" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
  if(NOT srcs)
    return()
  endif()
  add_executable(${name}_tests ${srcs})
  target_link_libraries(${name}_tests PRIVATE ${S_UNPARSED_ARGUMENTS} GTest::gtest GTest::gtest_main
                                              GTest::gmock)
  target_compile_definitions(${name}_tests PRIVATE ILMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                   ILMR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name}_tests WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}" DISCOVERY_TIMEOUT 60
                       NO_PRETTY_VALUES PROPERTIES TIMEOUT ${ILMR_GTEST_TIMEOUT})
  ilmr_label_tests(${name}_tests SLOW ${S_SLOW} REALTIME ${S_REALTIME} NETWORK ${S_NETWORK})
endfunction()

# ilmr_node_fixture(PREFIX WHAT): the Node packages of this folder's node/
# (package.json and the committed package-lock.json) installed by
# `npm ci` into the build tree as the ctest fixture PREFIX_node (test
# PREFIX_npm_ci). Sets PREFIX_node_dir in the caller, empty (with a warning
# naming WHAT is not registered) when node or npm is missing.
function(ilmr_node_fixture prefix what)
  find_program(ILMR_NODE node)
  find_program(ILMR_NPM npm)
  if(NOT ILMR_NODE OR NOT ILMR_NPM)
    message(WARNING "node/npm not found: ${what} are not registered; run scripts/install-deps.sh")
    set(${prefix}_node_dir "" PARENT_SCOPE)
    return()
  endif()
  set(dir "${CMAKE_CURRENT_BINARY_DIR}/node")
  configure_file("${CMAKE_CURRENT_SOURCE_DIR}/node/package.json" "${dir}/package.json" COPYONLY)
  configure_file("${CMAKE_CURRENT_SOURCE_DIR}/node/package-lock.json" "${dir}/package-lock.json"
                 COPYONLY)
  add_test(NAME ${prefix}_npm_ci
           COMMAND "${ILMR_NPM}" ci --no-audit --no-fund --loglevel=error
           WORKING_DIRECTORY "${dir}")
  set_tests_properties(${prefix}_npm_ci PROPERTIES FIXTURES_SETUP ${prefix}_node TIMEOUT 300
                                                   LABELS "slow;network")
  set(${prefix}_node_dir "${dir}" PARENT_SCOPE)
endfunction()

# ilmr_add_node_test(NAME n FIXTURE prefix TIMEOUT s [WORKING_DIRECTORY d]
#                    [ENVIRONMENT "A=1;B=2"] [LABELS l...] COMMAND ...): a test
# that needs the fixture of ilmr_node_fixture(prefix ...).
function(ilmr_add_node_test)
  cmake_parse_arguments(T "" "NAME;FIXTURE;TIMEOUT;WORKING_DIRECTORY" "ENVIRONMENT;LABELS;COMMAND"
                        ${ARGN})
  add_test(NAME ${T_NAME} COMMAND ${T_COMMAND} WORKING_DIRECTORY "${T_WORKING_DIRECTORY}")
  set_tests_properties(${T_NAME} PROPERTIES FIXTURES_REQUIRED ${T_FIXTURE}_node TIMEOUT ${T_TIMEOUT})
  if(T_ENVIRONMENT)
    set_tests_properties(${T_NAME} PROPERTIES ENVIRONMENT "${T_ENVIRONMENT}")
  endif()
  if(T_LABELS)
    set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

file(GLOB suites LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir ${suites})
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif()
endforeach()
