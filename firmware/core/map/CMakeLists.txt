# uvp_map: sonar beam ring, beam filter, ray traversal, occupancy/label mapper, camera footprint,
# map snapshot export. Design note: sdd.md.
add_library(uvp_map STATIC
  beam_ring.cpp
  beam_filter.cpp
  ray_trace.cpp
  occupancy_mapper.cpp
  map_snapshot.cpp)
target_link_libraries(uvp_map PUBLIC uvp_common PRIVATE uvp_firmware_flags)
