# model/: the robot model — the ROBO.INI loader, the bundled robots
# (models/*.ini, compiled in so tools work anywhere) and the body geometry.
# A vocabulary the checker, the lowering, the HAL and the runtime read, not
# part of the HAL. Depends on grammar/ only.
file(GLOB ILMR_MODEL_SOURCES CONFIGURE_DEPENDS robot_model*.cpp)
file(GLOB ILMR_MODEL_FILES CONFIGURE_DEPENDS models/*.ini)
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
