# Tests of the docs: the committed sections of docs/LANGUAGE.md and
# docs/ROBOT_MODEL.md equal what ilmr-docs generates from the tables, and
# README.md's commands run as written.
if(TARGET ilmr_docs)
  ilmr_add_test_suite(docs ilmr_docs ilmr_frontend ilmr_lang
    SLOW ReadmeCommands.EveryCommandRunsAsWritten)
  # readme_commands_test runs README.md's commands with the built tools.
  add_dependencies(docs_tests ilmr-docs ilmrc ilmr-run)
  if(TARGET ilmr-experiments)
    add_dependencies(docs_tests ilmr-experiments)
  endif()
endif()
