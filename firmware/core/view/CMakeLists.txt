# uvp_view: object map, surface normals, viewpoints, next-best view, sonar sector (sdd.md).
add_library(uvp_view STATIC
  object_map.cpp
  surface_normal.cpp
  viewpoints.cpp
  next_best_view.cpp
  sonar_sector.cpp)
target_link_libraries(uvp_view PUBLIC uvp_common PRIVATE uvp_firmware_flags)
