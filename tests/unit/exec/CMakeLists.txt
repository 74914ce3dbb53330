uvp_add_unit_test(test_exec_config test_fw_config.cpp LIBS uvp_exec_logic)
uvp_add_unit_test(test_exec_fsm test_fsm_nav.cpp LIBS uvp_exec_logic)
uvp_add_unit_test(test_exec_app test_flight_app.cpp LIBS uvp_exec)
# uvp-fw end to end: bad command lines and configs stop it with a message naming the key
# (EXE-20..25), and the built-in self-check passes (EXE-40).
if(TARGET uvp-fw AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME exec_fw_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fw_cli_check.sh $<TARGET_FILE:uvp-fw>)
  add_test(NAME exec_fw_self_check COMMAND $<TARGET_FILE:uvp-fw> --self-check)
  set_tests_properties(exec_fw_cli exec_fw_self_check PROPERTIES LABELS unit TIMEOUT 120)
endif()
