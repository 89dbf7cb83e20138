# Tests of the generated docs: the committed sections of docs/LANGUAGE.md and
# docs/ROBOT_MODEL.md equal what ilmr-docs generates from the tables.
if(TARGET ilmr_docs)
  ilmr_add_test_suite(docs ilmr_docs ilmr_frontend ilmr_lang)
  add_dependencies(docs_tests ilmr-docs)
endif()
