uvp_add_unit_test(test_plan test_risk_map.cpp test_rrt_star.cpp test_path_join.cpp LIBS uvp_plan)
