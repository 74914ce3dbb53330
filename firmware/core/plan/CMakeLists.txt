# uvp_plan: risk map (distance transform, validity, risk-integral cost) and fixed-capacity RRT*.
add_library(uvp_plan STATIC risk_map.cpp rrt_star.cpp path_join.cpp)
target_link_libraries(uvp_plan PUBLIC uvp_common PRIVATE uvp_firmware_flags)
