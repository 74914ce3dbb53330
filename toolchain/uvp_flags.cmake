# Compiler flag sets, as interface libraries that targets link to.
#
#   uvp_firmware_flags : everything that runs on the vehicle (firmware core, executive, HAL,
#                        protocols). No exceptions, no RTTI, warnings are errors, Eigen may not
#                        touch the heap (EIGEN_NO_MALLOC turns any attempt into an assertion).
#   uvp_host_flags     : host tools and tests. Exceptions allowed (yaml-cpp, OMPL need them).

add_library(uvp_firmware_flags INTERFACE)
target_compile_options(uvp_firmware_flags INTERFACE
  -fno-exceptions -fno-rtti
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wdouble-promotion
  -Werror)
# EIGEN_NO_MALLOC: Eigen asserts on any heap use. Fixed-size types never need it.
target_compile_definitions(uvp_firmware_flags INTERFACE EIGEN_NO_MALLOC EIGEN_MPL2_ONLY)

add_library(uvp_host_flags INTERFACE)
target_compile_options(uvp_host_flags INTERFACE -Wall -Wextra)
