uvp_add_unit_test(test_hal test_inprocess.cpp test_candump.cpp test_socketcan_host.cpp test_clock_rt.cpp
  LIBS uvp_hal uvp_hal_socketcan)
# The HAL is built without RTTI (firmware flags), so there is no typeinfo for UBSan's vptr check
# to compare against in sanitizer builds; -fno-sanitize=vptr is a no-op otherwise.
target_compile_options(test_hal PRIVATE -fno-sanitize=vptr)
target_link_options(test_hal PRIVATE -fno-sanitize=vptr)
