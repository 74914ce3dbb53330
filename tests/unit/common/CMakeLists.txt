uvp_add_unit_test(test_common test_grid.cpp LIBS uvp_common)
