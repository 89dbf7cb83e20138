# simulator/: one implementation of the HAL (ilmr_hal): worlds, vehicle
# kinematics, laser scanner, odometry and dead reckoning, fixes, battery,
# collisions, the SVG and trace writers. The bundled
# worlds (worlds/*.world) are compiled in, as hal/ does with the robot models.
file(GLOB ILMR_SIM_SOURCES CONFIGURE_DEPENDS *.cpp)
file(GLOB ILMR_WORLD_FILES CONFIGURE_DEPENDS worlds/*.world)
set(ILMR_BUNDLED_WORLDS_CPP "${CMAKE_CURRENT_BINARY_DIR}/bundled_worlds.cpp")
add_custom_command(
  OUTPUT "${ILMR_BUNDLED_WORLDS_CPP}"
  COMMAND ${CMAKE_COMMAND} -DOUT=${ILMR_BUNDLED_WORLDS_CPP} -DNAMESPACE=ilmr::sim
          -DSYMBOL=kBundledWorlds "-DFILES=${ILMR_WORLD_FILES}" -P
          ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${ILMR_WORLD_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding bundled worlds"
  VERBATIM)
add_library(ilmr_sim STATIC ${ILMR_SIM_SOURCES} "${ILMR_BUNDLED_WORLDS_CPP}")
target_link_libraries(ilmr_sim PUBLIC ilmr_hal Eigen3::Eigen fmt::fmt)
