# uvp-plancheck: the firmware RRT* against OMPL's RRTstar on the same problems (host tool).
find_package(ompl QUIET)
find_package(yaml-cpp QUIET)
find_package(nlohmann_json 3 QUIET)
if(NOT OMPL_FOUND OR NOT yaml-cpp_FOUND OR NOT nlohmann_json_FOUND)
  message(WARNING "uvp-plancheck not built: needs OMPL (libompl-dev), yaml-cpp and nlohmann-json")
  return()
endif()

# omplConfig.cmake lists Boost's unversioned .so files, which only Boost's -dev packages install;
# libompl.so already records its Boost run-time dependencies, so keep only what exists.
set(UVP_OMPL_LIBS "")
foreach(lib ${OMPL_LIBRARIES})
  if(NOT IS_ABSOLUTE "${lib}" OR EXISTS "${lib}")
    list(APPEND UVP_OMPL_LIBS "${lib}")
  endif()
endforeach()

add_executable(uvp-plancheck main.cpp problems.cpp)
target_include_directories(uvp-plancheck SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(uvp-plancheck PRIVATE uvp_plan uvp_map uvp_host_flags ${UVP_OMPL_LIBS}
                      yaml-cpp nlohmann_json::nlohmann_json)
