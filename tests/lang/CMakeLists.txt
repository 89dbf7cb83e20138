# Tests of grammar/'s tables: the catalog, the diagnostic registry, sources.
ilmr_add_test_suite(lang ilmr_lang)
