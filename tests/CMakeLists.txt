# tests/: GoogleTest suites through ctest, one folder per layer. Each folder's
# *_test.cpp files build into one executable named after the folder and link
# only the libraries that folder's CMakeLists.txt names. gtest_discover_tests
# registers every TEST with ctest.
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
                       PROPERTIES TIMEOUT 300)
endfunction()

file(GLOB suites LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir ${suites})
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif()
endforeach()
