# vcan tests of uvp-fw (firmware/exec/sdd.md, EXE-3x): a peer program plays the rest of the
# vehicle on vcan0 and starts uvp-fw itself, so it listens before the firmware's first frame.
add_executable(fw_vcan_peer fw_vcan_peer.cpp)
target_link_libraries(fw_vcan_peer PRIVATE uvp_exec uvp_hal_socketcan uvp_protocols uvp_host_flags)
set_target_properties(fw_vcan_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# TIMEOUT is the guest's wall-clock budget (boot included). The scenarios that assert a safe stop
# (dropout, sonar_dropout, servo_stall, stale_nav) first wait (up to 25 s) for the core to finish
# its initial scan and drive forward (~18 s): 70 s; the others take 10-20 s: 50 s.
foreach(scenario mission dropout flood ifdown sonar_dropout servo_stall forged_command stale_nav
        beam_burst)
  set(timeout 50)
  if(scenario MATCHES "^(dropout|sonar_dropout|servo_stall|stale_nav)$")
    set(timeout 70)
  endif()
  uvp_add_vcan_test(NAME vcan_fw_${scenario} TIMEOUT ${timeout}
    COMMAND $<TARGET_FILE:fw_vcan_peer> --fw $<TARGET_FILE:uvp-fw> --scenario ${scenario})
endforeach()
