# Firmware: the pure, allocation-free core (firmware/core/*), the heap monitor, and the
# executive uvp-fw (firmware/exec). Every target here links uvp_firmware_flags.
#
# Include root for the whole project is the repository root: #include "firmware/core/...".

add_library(uvp_common STATIC core/common/grid.cpp)
target_include_directories(uvp_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvp_common PUBLIC Eigen3::Eigen PRIVATE uvp_firmware_flags)

add_library(uvp_heap_monitor STATIC support/heap_monitor.cpp)
target_include_directories(uvp_heap_monitor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvp_heap_monitor PRIVATE uvp_firmware_flags)

# One static library per core unit; each unit's folder has its own CMakeLists.txt.
foreach(unit map view plan control servo mission)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/${unit}/CMakeLists.txt)
    add_subdirectory(core/${unit})
  endif()
endforeach()

# uvp_core: everything a flight program links.
add_library(uvp_core INTERFACE)
target_link_libraries(uvp_core INTERFACE uvp_common)
foreach(lib uvp_map uvp_view uvp_plan uvp_control uvp_servo uvp_mission)
  if(TARGET ${lib})
    target_link_libraries(uvp_core INTERFACE ${lib})
  endif()
endforeach()

# Fuzz tree: the numeric core units keep edge coverage but not comparison tracing. Their
# compares are on computed values (loop bounds, cell indices, distances), never on input bytes
# the mutator could match, and tracing them took 60 % of the planner and mission targets' time.
# The executive, the protocols and every fuzz harness keep full tracing (tests/fuzz/README.md).
if(UVP_BUILD_FUZZ)
  foreach(lib uvp_common uvp_map uvp_view uvp_plan uvp_control uvp_servo uvp_mission)
    if(TARGET ${lib})
      target_compile_options(${lib} PRIVATE -fno-sanitize-coverage=trace-cmp)
    endif()
  endforeach()
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/exec/CMakeLists.txt)
  add_subdirectory(exec)
endif()
