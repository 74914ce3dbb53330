# uvp_control: line-of-sight path following (surge and heading set-points).
add_library(uvp_control STATIC los_controller.cpp)
target_link_libraries(uvp_control PUBLIC uvp_common PRIVATE uvp_firmware_flags)
