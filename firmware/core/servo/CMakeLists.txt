# Sonar-head servo driver: pure logic (see sdd.md).
add_library(uvp_servo STATIC servo_driver.cpp)
target_link_libraries(uvp_servo PUBLIC uvp_common PRIVATE uvp_firmware_flags)
