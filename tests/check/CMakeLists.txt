# Tests of the static checker and skill resolution (frontend/checker, frontend/skills).
ilmr_add_test_suite(check ilmr_frontend)
