# vcan tests: real SocketCAN inside user-mode Linux (see uvp_vcan.cmake and run_in_uml.sh).
include(${CMAKE_CURRENT_SOURCE_DIR}/uvp_vcan.cmake)
if(CMAKE_CROSSCOMPILING)
  return()  # UML runs host binaries only
endif()

add_executable(test_vcan_socketcan test_vcan_socketcan.cpp)
target_link_libraries(test_vcan_socketcan PRIVATE uvp_test_support uvp_host_flags
  uvp_hal_socketcan uvp_protocols)
set_target_properties(test_vcan_socketcan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# Catch2 test spec: "[A],[B]" runs the cases tagged A or B.
uvp_add_vcan_test(NAME vcan_socketcan_roundtrip
  COMMAND $<TARGET_FILE:test_vcan_socketcan> "[HAL-13],[HAL-17]")
uvp_add_vcan_test(NAME vcan_socketcan_filters
  COMMAND $<TARGET_FILE:test_vcan_socketcan> "[HAL-14]")
uvp_add_vcan_test(NAME vcan_socketcan_down_up
  COMMAND $<TARGET_FILE:test_vcan_socketcan> "[HAL-15]")
# The harness itself: modules loaded, interfaces up, can-utils work, statuses come back.
uvp_add_vcan_test(NAME vcan_harness_selftest
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/harness_selftest.sh)
# A failing command must fail the test (guards against a harness that always says "passed"):
# the guest exits 3, and WILL_FAIL turns that expected failure into a pass.
uvp_add_vcan_test(NAME vcan_harness_reports_failure COMMAND sh -c "exit 3" WILL_FAIL)
# ...and it fails, saying why, when no guest can start (host-only check, no boot).
add_test(NAME vcan_harness_cannot_start
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/harness_cannot_start.sh ${CMAKE_BINARY_DIR}/vcan-jobs/cannot_start)
set_tests_properties(vcan_harness_cannot_start PROPERTIES LABELS "vcan" TIMEOUT 30)

# Later vcan tests: one folder each under tests/vcan/<name>/ with a CMakeLists.txt.
file(GLOB uvp_vcan_children LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(child ${uvp_vcan_children})
  if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()
# Built without RTTI below (firmware flags): no typeinfo for UBSan's vptr check in sanitizer builds.
target_compile_options(test_vcan_socketcan PRIVATE -fno-sanitize=vptr)
target_link_options(test_vcan_socketcan PRIVATE -fno-sanitize=vptr)
