# vcan mission (issue 7): uvp-fw and uvp-sim as separate processes on vcan0 in user-mode Linux,
# on the built-in single block, under three minutes of wall time. Time scale 8 (a test aid, both
# processes on mission time = CLOCK_MONOTONIC * 8): a 250..750 s mission takes 30..95 s of wall
# time (seed 1 with the inspection pass, MIS-31: 742 s, 98 s with the boot); at 8 no safety
# fault was seen in the heartbeats (only a few informational overruns).
# Asserts end_reason complete, zero collisions and coverage >= 0.95 from metrics.json.
# check_run is defined later (tests/sim); the generator expression resolves it at generate time.
if(TARGET uvp-sim AND TARGET uvp-fw)
  uvp_add_vcan_test(NAME vcan_sim_mission_single_block TIMEOUT 175
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_mission.sh $<TARGET_FILE:uvp-sim> $<TARGET_FILE:uvp-fw>
            $<TARGET_FILE:check_run> ${CMAKE_CURRENT_BINARY_DIR}/out 8 0.95
    LABELS sim)
  # COST: ctest -j starts the longest tests first (a fresh tree has no timing history), so the
  # minute of this one overlaps the short tests instead of running alone at the end.
  set_tests_properties(vcan_sim_mission_single_block PROPERTIES COST 70)
endif()
