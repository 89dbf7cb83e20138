# tests/: GoogleTest suites through ctest, one folder per layer. Each folder's
# *_test.cpp files build into one executable named after the folder and link
# only the libraries that folder's CMakeLists.txt names. gtest_discover_tests
# registers every TEST with ctest, named Suite.Test; a parameterised test is
# Prefix/Suite.Test/NAME, NAME from its INSTANTIATE_TEST_SUITE_P's name
# generator (NO_PRETTY_VALUES: the parameter's printed bytes never enter a
# name, so `ctest --rerun-failed` can find the test again).
#
# Files. A test writes only into a folder of its own and removes it:
# tests/common/temp_dir.h (TempDir, mkdtemp under $TMPDIR or /tmp) in C++,
# fs.mkdtempSync + rmSync in Node, tempfile.TemporaryDirectory in Python.
# No test uses a fixed path in /tmp; a full run leaves nothing there.
include(GoogleTest)
set(ILMR_TEST_DATA "${PROJECT_SOURCE_DIR}")

# ilmr_add_test_suite(NAME LIBS...): NAME_tests from tests/NAME/*_test.cpp.
function(ilmr_add_test_suite name)
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
  if(NOT srcs)
    return()
  endif()
  add_executable(${name}_tests ${srcs})
  target_link_libraries(${name}_tests PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name}_tests PRIVATE ILMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                   ILMR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name}_tests WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}" DISCOVERY_TIMEOUT 60
                       NO_PRETTY_VALUES PROPERTIES TIMEOUT 300)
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
  set_tests_properties(${prefix}_npm_ci PROPERTIES FIXTURES_SETUP ${prefix}_node TIMEOUT 300)
  set(${prefix}_node_dir "${dir}" PARENT_SCOPE)
endfunction()

# ilmr_add_node_test(NAME n FIXTURE prefix TIMEOUT s [WORKING_DIRECTORY d]
#                    [ENVIRONMENT "A=1;B=2"] COMMAND ...): a test that needs the
# fixture of ilmr_node_fixture(prefix ...).
function(ilmr_add_node_test)
  cmake_parse_arguments(T "" "NAME;FIXTURE;TIMEOUT;WORKING_DIRECTORY" "ENVIRONMENT;COMMAND" ${ARGN})
  add_test(NAME ${T_NAME} COMMAND ${T_COMMAND} WORKING_DIRECTORY "${T_WORKING_DIRECTORY}")
  set_tests_properties(${T_NAME} PROPERTIES FIXTURES_REQUIRED ${T_FIXTURE}_node TIMEOUT ${T_TIMEOUT})
  if(T_ENVIRONMENT)
    set_tests_properties(${T_NAME} PROPERTIES ENVIRONMENT "${T_ENVIRONMENT}")
  endif()
endfunction()

file(GLOB suites LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir ${suites})
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif()
endforeach()
