# Host unit tests, one folder per unit under test.
foreach(dir support common map view plan control servo mission protocols hal exec sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
