# Tests. Labels: unit (host, fast), vcan (real SocketCAN in user-mode Linux), cross (firmware
# unit tests built for aarch64, run under qemu-aarch64), fuzz (short libFuzzer runs), sim
# (closed-loop missions).
find_package(Catch2 2 REQUIRED)

add_library(uvp_catch_main STATIC support/catch_main.cpp)
target_link_libraries(uvp_catch_main PUBLIC Catch2::Catch2)

add_library(uvp_test_support INTERFACE)
target_include_directories(uvp_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(uvp_test_support INTERFACE uvp_catch_main uvp_heap_monitor)

# uvp_add_unit_test(NAME src... LIBS lib...): one Catch2 binary, one CTest test, label unit.
function(uvp_add_unit_test name)
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE uvp_test_support uvp_host_flags ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name})
  set(labels unit ${ARG_LABELS})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 300)
endfunction()

foreach(dir unit vcan cross fuzz sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
