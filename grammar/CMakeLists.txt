# grammar/: the language's definition. The normative EBNF (ilmr.ebnf), the
# example tasks, and the vocabulary tables every other layer expands: the
# command catalog, the diagnostic registry, the variable fields (fields.def),
# named limits and defaults, source locations; and the small shared headers
# every layer may reach: the one pose type with π and the angle wrap
# (geometry.h) and the ASCII case fold (ascii.h).
# Depends on fmt (and nlohmann-json for the JSON form of diagnostics);
# everything else depends on it.
add_library(ilmr_lang STATIC source.cpp diagnostics.cpp diagnostic_help.cpp command_catalog.cpp
                            catalog_reference.cpp result.cpp files.cpp)
target_include_directories(ilmr_lang PUBLIC ${PROJECT_SOURCE_DIR})
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(ilmr_lang PUBLIC fmt::fmt PRIVATE nlohmann_json::nlohmann_json)
