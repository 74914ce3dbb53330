# uvp_add_vcan_test(NAME name COMMAND cmd [args...] [TIMEOUT seconds] [LABELS extra...] [WILL_FAIL])
#
# Registers a CTest test (label `vcan`) that runs `cmd args...` inside user-mode Linux with real
# kernel CAN (vcan0, vcan1 up), via tests/vcan/run_in_uml.sh. The command may use generator
# expressions ($<TARGET_FILE:tgt>) and can-utils (cansend, candump, cangen), and may run
# `ip link set vcan0 down/up` (it is root inside the guest). Its output and exit status come
# back to CTest. When the harness cannot start, the test FAILS saying why; with
# UVP_VCAN_ALLOW_SKIP=1 in the environment it is reported as skipped instead (exit 77).
# TIMEOUT (default 50 s) is the guest's wall-clock budget, boot included (~2 s). WILL_FAIL: the
# command is expected to fail (CTest inverts the result). In a cross build nothing is added.
#
# Include this file from anywhere (include guard): include(${PROJECT_SOURCE_DIR}/tests/vcan/uvp_vcan.cmake)
include_guard(GLOBAL)

set(UVP_VCAN_DIR ${CMAKE_CURRENT_LIST_DIR})

if(NOT TARGET uvp_uml_xstate_shim AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  # Preloaded into linux.uml: lets UML 6.1 run on hosts with AVX-512/AMX (see the file).
  add_library(uvp_uml_xstate_shim SHARED ${UVP_VCAN_DIR}/uml_xstate_shim.c)
  target_link_libraries(uvp_uml_xstate_shim PRIVATE ${CMAKE_DL_LIBS})
  set_target_properties(uvp_uml_xstate_shim PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
endif()

function(uvp_add_vcan_test)
  cmake_parse_arguments(ARG "WILL_FAIL" "NAME;TIMEOUT" "COMMAND;LABELS" ${ARGN})
  if(NOT ARG_NAME OR NOT ARG_COMMAND)
    message(FATAL_ERROR "uvp_add_vcan_test: NAME and COMMAND are required")
  endif()
  if(CMAKE_CROSSCOMPILING)
    return()  # UML runs host binaries only; the cross build has the `cross` label instead
  endif()
  set(timeout 50)
  if(ARG_TIMEOUT)
    set(timeout ${ARG_TIMEOUT})
  endif()
  set(shim_args)
  if(TARGET uvp_uml_xstate_shim)
    set(shim_args --shim $<TARGET_FILE:uvp_uml_xstate_shim>)
  endif()
  math(EXPR ctest_timeout "${timeout} + 30")
  add_test(NAME ${ARG_NAME}
    COMMAND ${UVP_VCAN_DIR}/run_in_uml.sh
      --job ${CMAKE_BINARY_DIR}/vcan-jobs/${ARG_NAME}
      --timeout ${timeout}
      ${shim_args}
      --cwd ${CMAKE_CURRENT_BINARY_DIR}
      -- ${ARG_COMMAND})
  set_tests_properties(${ARG_NAME} PROPERTIES
    LABELS "vcan;${ARG_LABELS}"
    SKIP_RETURN_CODE 77
    TIMEOUT ${ctest_timeout})
  if(ARG_WILL_FAIL)
    set_tests_properties(${ARG_NAME} PROPERTIES WILL_FAIL TRUE)
  endif()
endfunction()
