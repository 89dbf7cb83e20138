# runtime/: motion, robot-independent. Reference paths (Bezier, arcs,
# polylines), the three-curvature position controller, movement plans and
# the path follower. Pure math reached through the robot model only; the
# simulator and the HAL are not linked here.
file(GLOB ILMR_RUNTIME_SOURCES CONFIGURE_DEPENDS *.cpp)
add_library(ilmr_runtime STATIC ${ILMR_RUNTIME_SOURCES})
target_link_libraries(ilmr_runtime PUBLIC ilmr_model Eigen3::Eigen PRIVATE fmt::fmt)
target_compile_features(ilmr_runtime PUBLIC cxx_std_20)
