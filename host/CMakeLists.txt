# Host tools: they run beside the vehicle, never on it, and may allocate and throw.
foreach(tool sim plancheck bench replay common)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
