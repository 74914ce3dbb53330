uvp_add_unit_test(test_mission test_explorer.cpp test_face_run.cpp LIBS uvp_mission)
