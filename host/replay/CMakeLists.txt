# uvp_replay: a recorded candump log through the flight firmware offline (see sdd.md).
# uvp-replay: the executable. Host code (may allocate and throw); links the real firmware core.
add_library(uvp_replay STATIC replay.cpp firmware_view.cpp)
target_include_directories(uvp_replay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvp_replay
  PUBLIC uvp_sim uvp_exec uvp_mission uvp_hal uvp_protocols PRIVATE uvp_host_flags)
target_compile_options(uvp_replay PRIVATE -Wshadow -Wpedantic)

add_executable(uvp-replay main.cpp)
target_link_libraries(uvp-replay PRIVATE uvp_replay uvp_sim uvp_host_flags)
