ilmr_add_test_suite(sim ilmr_sim)
