# Map unit tests (requirements MAP-xx in firmware/core/map/sdd.md).
find_package(Threads REQUIRED)
uvp_add_unit_test(test_map_ring test_beam_ring.cpp LIBS uvp_map Threads::Threads LABELS tsan)
uvp_add_unit_test(test_map_filter test_beam_filter.cpp LIBS uvp_map)
uvp_add_unit_test(test_map_trace test_ray_trace.cpp LIBS uvp_map)
uvp_add_unit_test(test_map_mapper test_occupancy_mapper.cpp LIBS uvp_map)
uvp_add_unit_test(test_map_camera test_camera.cpp LIBS uvp_map)
uvp_add_unit_test(test_map_snapshot test_map_snapshot.cpp LIBS uvp_map)
