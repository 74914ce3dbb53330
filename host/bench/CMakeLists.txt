# uvp-bench: measures the firmware core; prints one JSON object. Sections register themselves
# (bench_registry.hpp); add a section by adding its .cpp here.
find_package(octomap REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(uvp-bench
  main.cpp
  bench_registry.cpp
  section_map.cpp
  bench_cycle.cpp)
target_include_directories(uvp-bench PRIVATE ${PROJECT_SOURCE_DIR} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(uvp-bench PRIVATE
  uvp_map uvp_heap_monitor nlohmann_json::nlohmann_json ${OCTOMAP_LIBRARIES} uvp_host_flags)
# Section "cycle" (bench_cycle.cpp): the executive with the Explorer, at full capacity.
target_link_libraries(uvp-bench PRIVATE uvp_exec uvp_hal_socketcan uvp_mission)
