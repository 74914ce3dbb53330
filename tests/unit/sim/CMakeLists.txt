# Unit tests of the simulator (host code). The sample worlds are copied from ../shared/worlds
# into tests/sim/worlds, so a clone is self-contained.
if(TARGET uvp_sim)
  set(UVP_SIM_WORLDS_DIR "${PROJECT_SOURCE_DIR}/tests/sim/worlds" CACHE PATH "Directory of the sample world files")
  uvp_add_unit_test(test_sim
    test_world.cpp test_truth.cpp test_vehicle_sonar.cpp test_camera_metrics.cpp test_runner.cpp test_outputs.cpp
    test_firmware_tuning.cpp
    LIBS uvp_sim uvp_sim_firmware)
  target_compile_definitions(test_sim PRIVATE UVP_SIM_WORLDS_DIR="${UVP_SIM_WORLDS_DIR}")
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(UVP_CAIRO_TEST REQUIRED IMPORTED_TARGET cairo)
  target_link_libraries(test_sim PRIVATE PkgConfig::UVP_CAIRO_TEST)
endif()
