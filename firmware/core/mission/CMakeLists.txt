# uvp_mission: the Explorer, the inspection method as one steppable object (sdd.md).
add_library(uvp_mission STATIC explorer.cpp face_run.cpp)
target_link_libraries(uvp_mission PUBLIC uvp_common uvp_map uvp_view uvp_plan uvp_control
                      PRIVATE uvp_firmware_flags)
