# tools/live/: the live interpreter. LiveSession turns lines of text into a
# growing, running program through the compile pipeline (bytecode/compile.h)
# and LowerAppend; LiveRobot runs it on the simulated robot (the host's
# RobotStack); the REPL
# (`ilmr-run --live`, libedit) and the planner link (`ilmr-run --listen`,
# JSON-RPC over a socket, nlohmann-json) feed it from LiveHost's loop. It sits
# above frontend, bytecode and vm, which is why it is a tool library and not
# part of vm/ (the VM knows no frontend).
add_library(ilmr_live STATIC live_session.cpp)
target_link_libraries(ilmr_live PUBLIC ilmr_vm ilmr_bytecode ilmr_frontend ilmr_model PRIVATE fmt::fmt)
target_include_directories(ilmr_live PUBLIC ${PROJECT_SOURCE_DIR})

find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)
add_library(ilmr_live_host STATIC live_robot.cpp json_forms.cpp planner_link.cpp repl.cpp
                                  live_host.cpp)
target_link_libraries(ilmr_live_host PUBLIC ilmr_live ilmr_host ilmr_driver ilmr_rpc
                                            nlohmann_json::nlohmann_json
                                     PRIVATE PkgConfig::LIBEDIT fmt::fmt)
