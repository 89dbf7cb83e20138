# Tests of tools/live: the live interpreter's engine (LiveSession) with the
# VM tests' scripted command doubles (tests/vm/fakes.h); the planner link
# driven by a real Python-stdlib client over Unix and TCP loopback sockets
# (planner_link_test.py, one ctest entry per class); the REPL in a real
# terminal (tmux) and from a script; the docs/LIVE.md planner example.
# The 1,000 lines/s soak runs 3 s in the default suite (live.py.Soak); the
# full 30 s is live.py.SoakLong, built with -DILMR_SOAK=ON and labelled
# `soak` (ctest -L soak). The Python tests drive ilmr-run in real time
# over a socket (the planner link's; the REPL's tmux server's): labelled
# `realtime` and `network`, all but live.py.Tcp also `slow`
# (tests/CMakeLists.txt says what each label means).
ilmr_add_test_suite(live ilmr_live)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND TARGET ilmr-run)
  set(env "ILMR_RUN=$<TARGET_FILE:ilmr-run>")
  foreach(cls Driving Events Control Faults Tcp Soak)
    add_test(NAME live.py.${cls}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/planner_link_test.py -v ${cls})
    set(labels "realtime;network")
    if(NOT cls STREQUAL "Tcp")
      list(APPEND labels slow)
    endif()
    set_tests_properties(live.py.${cls} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 180
                                                   LABELS "${labels}")
  endforeach()
  option(ILMR_SOAK "Register the long soak tests (ctest -L soak)" OFF)
  if(ILMR_SOAK)
    add_test(NAME live.py.SoakLong
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/planner_link_test.py -v Soak)
    set_tests_properties(live.py.SoakLong PROPERTIES ENVIRONMENT "${env};ILMR_SOAK_SECONDS=30"
                                                     TIMEOUT 300 LABELS "soak;slow;realtime;network")
  endif()
  foreach(t repl_test docs_example_test)
    add_test(NAME live.py.${t} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.py -v)
    set_tests_properties(live.py.${t} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 180
                                                 LABELS "slow;realtime;network")
  endforeach()
endif()
