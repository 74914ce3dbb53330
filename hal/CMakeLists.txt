# Hardware abstraction: CAN (SocketCAN and in-process backends), clock, real-time set-up.
# See hal/sdd.md. Everything here runs on the vehicle: uvp_firmware_flags.
#
#   uvp_hal            interface (can_bus.hpp), frame/status types, in-process hub, clock,
#                      rt helpers, candump log reader/writer. Portable (no sockets).
#   uvp_hal_socketcan  the Linux SocketCAN backend.
add_library(uvp_hal STATIC
  can_frame.cpp
  clock.cpp
  rt.cpp
  candump_log.cpp
  inprocess/inprocess_bus.cpp)
target_include_directories(uvp_hal PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvp_hal PUBLIC uvp_common PRIVATE uvp_firmware_flags)

add_library(uvp_hal_socketcan STATIC socketcan/socketcan_bus.cpp)
target_link_libraries(uvp_hal_socketcan PUBLIC uvp_hal PRIVATE uvp_firmware_flags)
