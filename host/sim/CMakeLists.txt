# uvp_sim: the closed-loop simulator's world, sensors, vehicle, metrics, figures and CLI (host code,
# may allocate and throw). uvp-sim: the executable. See sdd.md.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(UVP_CAIRO REQUIRED IMPORTED_TARGET cairo)

add_library(uvp_sim STATIC
  autonomy.cpp builtin_world.cpp camera.cpp cli.cpp figures.cpp metrics.cpp runner.cpp
  scripted_autonomy.cpp sonar.cpp truth.cpp vehicle.cpp world.cpp)
target_include_directories(uvp_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvp_sim
  PUBLIC uvp_common uvp_map uvp_heap_monitor Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp PkgConfig::UVP_CAIRO uvp_host_flags)
target_compile_options(uvp_sim PRIVATE -Wshadow -Wpedantic)

# The real firmware behind the Autonomy boundary (FlightApp + Explorer over the in-process bus).
add_library(uvp_sim_firmware STATIC firmware_autonomy.cpp firmware_tuning.cpp)
target_link_libraries(uvp_sim_firmware
  PUBLIC uvp_sim uvp_replay uvp_exec uvp_mission uvp_hal uvp_protocols PRIVATE uvp_host_flags)

# --can IFACE: the simulator's side of the real protocol on SocketCAN; its map comes from
# replaying the recorded traffic through the firmware core (uvp_replay, host/replay/).
add_library(uvp_sim_can STATIC can_autonomy.cpp)
target_link_libraries(uvp_sim_can
  PUBLIC uvp_sim uvp_replay uvp_hal_socketcan uvp_protocols PRIVATE uvp_host_flags)

add_executable(uvp-sim main.cpp)
target_link_libraries(uvp-sim PRIVATE uvp_sim uvp_sim_firmware uvp_sim_can uvp_replay uvp_host_flags)
