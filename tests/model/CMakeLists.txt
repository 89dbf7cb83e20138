# Tests of model/robot_model: the ROBO.INI parser, the bundled robots, loading.
ilmr_add_test_suite(model ilmr_model)
