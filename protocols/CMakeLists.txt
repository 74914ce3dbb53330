# CAN message set, codec, end-to-end protection, DBC generation (see protocols/sdd.md).
#
#   uvp_protocols       message set (message_set.hpp), codec, E2E checker, channels. Firmware flags.
#   uvp_protocols_dbc   DBC writer (build-time/host code: allocates a std::string), used by
#                       uvp-dbcgen and the DBC test. Never linked into uvp-fw. Compiled with the
#                       firmware flags anyway, so every source under protocols/ is -fno-exceptions.
#   uvp-dbcgen          writes the DBC; target uvp_dbc_update regenerates protocols/uvp.dbc.
add_library(uvp_protocols STATIC codec.cpp e2e.cpp)
target_include_directories(uvp_protocols PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvp_protocols PUBLIC uvp_hal uvp_common PRIVATE uvp_firmware_flags)

add_library(uvp_protocols_dbc STATIC dbc/dbc_writer.cpp)
target_link_libraries(uvp_protocols_dbc PUBLIC uvp_protocols PRIVATE uvp_firmware_flags)

add_executable(uvp-dbcgen dbc/uvp_dbcgen.cpp)
target_link_libraries(uvp-dbcgen PRIVATE uvp_protocols_dbc uvp_firmware_flags)

add_custom_target(uvp_dbc_update
  COMMAND uvp-dbcgen ${CMAKE_CURRENT_SOURCE_DIR}/uvp.dbc
  COMMENT "Regenerating protocols/uvp.dbc from the message set"
  VERBATIM)
