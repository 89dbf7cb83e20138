# hal/: the robot-independent hardware abstraction. ilmr_model is the robot
# model (ROBO.INI loader and the bundled robots in hal/models/); ilmr_hal is
# the interface the runtime talks to (pose, scans, fixes, actuators, modes).
# Depends on grammar/ only; the simulator and real robots implement ilmr_hal.
file(GLOB ILMR_MODEL_SOURCES CONFIGURE_DEPENDS robot_model*.cpp)
file(GLOB ILMR_MODEL_FILES CONFIGURE_DEPENDS models/*.ini)
# The bundled models are compiled into the library so tools work anywhere.
set(ILMR_BUNDLED_CPP "${CMAKE_CURRENT_BINARY_DIR}/bundled_models.cpp")
add_custom_command(
  OUTPUT "${ILMR_BUNDLED_CPP}"
  COMMAND ${CMAKE_COMMAND} -DOUT=${ILMR_BUNDLED_CPP} -DNAMESPACE=ilmr -DSYMBOL=kBundledModels
          "-DFILES=${ILMR_MODEL_FILES}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${ILMR_MODEL_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding bundled robot models"
  VERBATIM)
add_library(ilmr_model STATIC ${ILMR_MODEL_SOURCES} "${ILMR_BUNDLED_CPP}")
target_link_libraries(ilmr_model PUBLIC ilmr_lang)

add_library(ilmr_hal STATIC hal.cpp)
target_link_libraries(ilmr_hal PUBLIC ilmr_model Eigen3::Eigen)
add_subdirectory(ros2)
