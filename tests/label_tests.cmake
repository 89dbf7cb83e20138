# Read by ctest, not by cmake: sets the LABELS of the tests
# gtest_discover_tests found in one executable. ilmr_label_tests
# (tests/CMakeLists.txt) writes a TARGET_labels.cmake that sets
#   _ilmr_target                              the executable (its discovered
#                                             names are ${_ilmr_target}_TESTS)
#   _ilmr_slow, _ilmr_realtime, _ilmr_network gtest-style patterns
# and includes this file. A name gets every label one of whose patterns
# matches it whole (`.` is literal, `*` any run, `?` one character); a
# pattern that matches no name is warned about, so a renamed test does not
# silently lose its label.
set(_ilmr_matched)
foreach(_ilmr_test IN LISTS ${_ilmr_target}_TESTS)
  set(_ilmr_labels)
  foreach(_ilmr_label slow realtime network)
    foreach(_ilmr_pattern IN LISTS _ilmr_${_ilmr_label})
      string(REPLACE "." "\\." _ilmr_re "${_ilmr_pattern}")
      string(REPLACE "*" ".*" _ilmr_re "${_ilmr_re}")
      string(REPLACE "?" "." _ilmr_re "${_ilmr_re}")
      if(_ilmr_test MATCHES "^${_ilmr_re}$")
        list(APPEND _ilmr_labels ${_ilmr_label})
        list(APPEND _ilmr_matched "${_ilmr_pattern}")
      endif()
    endforeach()
  endforeach()
  if(_ilmr_labels)
    list(REMOVE_DUPLICATES _ilmr_labels)
    set_tests_properties("${_ilmr_test}" PROPERTIES LABELS "${_ilmr_labels}")
  endif()
endforeach()
# Before the first build the list is empty: nothing to check yet.
if(${_ilmr_target}_TESTS)
  foreach(_ilmr_pattern IN LISTS _ilmr_slow _ilmr_realtime _ilmr_network)
    # list(FIND), not IN_LIST: ctest reads this file under CMake's old policies.
    list(FIND _ilmr_matched "${_ilmr_pattern}" _ilmr_at)
    if(_ilmr_at EQUAL -1)
      message(WARNING "${_ilmr_target}: the label pattern `${_ilmr_pattern}` matches no test")
    endif()
  endforeach()
endif()
