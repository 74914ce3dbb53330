uvp_add_unit_test(test_mission test_explorer.cpp LIBS uvp_mission)
