# Tests. Labels: unit (host, fast), vcan (real SocketCAN in user-mode Linux), cross (firmware
# unit tests built for aarch64, run under qemu-aarch64), fuzz (short libFuzzer runs), sim
# (closed-loop missions).
find_package(Catch2 2 REQUIRED)

add_library(uvp_catch_main STATIC support/catch_main.cpp)
target_link_libraries(uvp_catch_main PUBLIC Catch2::Catch2)

add_library(uvp_test_support INTERFACE)
target_include_directories(uvp_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(uvp_test_support INTERFACE uvp_catch_main uvp_heap_monitor Eigen3::Eigen)

# One precompiled header for every unit test: Catch2 and Eigen take about 3 of the 7 s a test file
# needs to compile (gcc 12, -O2), in each of the default, asan and aarch64 trees. It is built once
# by this anchor target, with the flags every test has, and reused by each test (REUSE_FROM). A
# test whose flags differ enough for gcc to refuse the header parses the headers as before.
add_library(uvp_test_pch OBJECT support/test_pch_anchor.cpp)
target_link_libraries(uvp_test_pch PRIVATE uvp_test_support uvp_host_flags)
target_precompile_headers(uvp_test_pch PRIVATE <catch2/catch.hpp> <Eigen/Core>
  <algorithm> <cmath> <cstdint> <limits> <string> <vector>)

# The tests that run more than one thread (label tsan): the only ones ThreadSanitizer can find a
# race in, so the tsan tree builds and runs just these (preset tsan, target uvp_tsan_tests).
add_custom_target(uvp_tsan_tests)

# uvp_add_unit_test(NAME src... LIBS lib... [LABELS extra...]): one Catch2 binary, one CTest
# test, label unit (plus the extra labels; tsan also adds it to uvp_tsan_tests).
function(uvp_add_unit_test name)
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE uvp_test_support uvp_host_flags ${ARG_LIBS})
  target_precompile_headers(${name} REUSE_FROM uvp_test_pch)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name})
  set(labels unit ${ARG_LABELS})
  if("tsan" IN_LIST ARG_LABELS)
    add_dependencies(uvp_tsan_tests ${name})
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 300)
endfunction()

foreach(dir unit vcan cross fuzz sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
