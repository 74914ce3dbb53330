# Host unit tests, one folder per unit under test. Folders for host tools (sim, plancheck,
# bench) are only added when host tools are built (not in the cross or sanitizer trees).
set(uvp_firmware_test_dirs support common map view plan control servo mission protocols hal exec)
set(uvp_host_test_dirs sim host)
set(dirs ${uvp_firmware_test_dirs})
if(UVP_BUILD_HOST_TOOLS)
  list(APPEND dirs ${uvp_host_test_dirs})
endif()
foreach(dir ${dirs})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
