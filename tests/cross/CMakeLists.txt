# Label `cross`: the firmware's unit tests built with the aarch64 cross toolchain and run under
# qemu-aarch64 (the vehicle computer's architecture). The test configures and builds its own tree
# (build-aarch64, preset `aarch64`), so it checks the cross build itself, not only the results.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME cross_aarch64_unit
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_cross.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties(cross_aarch64_unit PROPERTIES LABELS cross TIMEOUT 1800 RUN_SERIAL TRUE)
endif()
