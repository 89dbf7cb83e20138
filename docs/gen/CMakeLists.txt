# docs/gen/: ilmr-docs, the generator of the reference parts of the docs from
# the tables (the command catalog into docs/LANGUAGE.md, the robot-model
# parameters into docs/ROBOT_MODEL.md, the simulator's fault kinds into
# docs/RELIABILITY.md). The logic is the library ilmr_docs so
# tests/docs can check that the committed files match what it generates; no
# product links it (the command reference ilmr-mcp serves is grammar's,
# grammar/catalog_reference.h).
add_library(ilmr_docs STATIC docs_gen.cpp)
target_link_libraries(ilmr_docs PUBLIC ilmr_lang ilmr_model ilmr_sim)

add_executable(ilmr-docs gen_docs.cpp)
target_link_libraries(ilmr-docs PRIVATE ilmr_docs CLI11::CLI11)
