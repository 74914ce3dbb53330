uvp_add_unit_test(test_view
  test_object_map.cpp
  test_surface_normal.cpp
  test_viewpoints.cpp
  test_next_best_view.cpp
  test_sonar_sector.cpp
  test_view_timing.cpp
  LIBS uvp_view)
