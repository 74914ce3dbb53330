# Executive: config parser, FlightApp (mission state machine, supervisor, bus routing) and the
# uvp-fw program (see sdd.md and RUNNING.md).
#
#   uvp_exec_logic  the pure parts (config parser, state machine, nav history): no hal/protocols,
#                   testable and fuzzable alone.
#   uvp_exec        FlightApp + the protocol adapter (fw_wire) + the self-check.
#   uvp-fw          the vehicle program (main.cpp).
add_library(uvp_exec_logic STATIC fw_config.cpp mission_fsm.cpp nav_history.cpp)
target_link_libraries(uvp_exec_logic PUBLIC uvp_common PRIVATE uvp_firmware_flags)

add_library(uvp_exec STATIC flight_app.cpp fw_wire.cpp bench_peer.cpp self_check.cpp)
target_link_libraries(uvp_exec
  PUBLIC uvp_exec_logic uvp_servo uvp_map uvp_protocols uvp_hal uvp_heap_monitor uvp_common
  PRIVATE uvp_firmware_flags)

add_executable(uvp-fw main.cpp)
target_link_libraries(uvp-fw PRIVATE uvp_exec uvp_hal_socketcan uvp_firmware_flags)
target_link_libraries(uvp-fw PRIVATE uvp_mission)
