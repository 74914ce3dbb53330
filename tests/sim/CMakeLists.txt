# Closed-loop simulator tests that run the uvp-sim executable (label sim).
if(TARGET uvp-sim)
  set(_out ${CMAKE_BINARY_DIR}/tests/sim-out)
  # The scripted autonomy is a ground-truth TEST DRIVER, not the firmware: this checks the
  # executable's plumbing (world, run, outputs, exit code), not the mission performance.
  add_test(NAME sim_cli_scripted_single_block
           COMMAND sh -c "rm -rf '${_out}/scripted' && '$<TARGET_FILE:uvp-sim>' --autonomy scripted --quiet --seed 2 --out '${_out}/scripted' && test -s '${_out}/scripted/metrics.json' && test -s '${_out}/scripted/map.png' && test -s '${_out}/scripted/map.svg' && test -s '${_out}/scripted/trajectory.csv' && grep -q '\"end_reason\": \"complete\"' '${_out}/scripted/metrics.json'")
  # Bad input exits 2 with one line on stderr.
  add_test(NAME sim_cli_bad_input_exit_2
           COMMAND sh -c "mkdir -p '${_out}' && '$<TARGET_FILE:uvp-sim>' --autonomy scripted --noise loud 2>'${_out}/bad.err'; rc=$?; test $rc -eq 2 && test $(wc -l < '${_out}/bad.err') -eq 1")
  set_tests_properties(sim_cli_scripted_single_block sim_cli_bad_input_exit_2 PROPERTIES LABELS sim TIMEOUT 120)
  # The pivot-corner test driver (ground truth, host/sim/doc/views-ceiling.md) flies each face
  # square and turns in place past each corner: on the single block, seed 1, it must finish,
  # cover the block and keep >= 0.70 of its frames within 5 degrees (0.80 measured; the arc
  # driver, which rounds the corners on the wall, gets 0.53).
  add_test(NAME sim_scripted_pivot_views
           COMMAND sh -c "rm -rf '${_out}/scripted-pivot' && '$<TARGET_FILE:uvp-sim>' --autonomy scripted-pivot --quiet --seed 1 --out '${_out}/scripted-pivot' && '$<TARGET_FILE:check_run>' metrics '${_out}/scripted-pivot/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98 --min-views 0.70")
  # The wide-pivot driver turns where the camera cannot see either face: >= 0.90 (0.962
  # measured; views-ceiling.md has seeds 1-10 of every sample world).
  add_test(NAME sim_scripted_wide_pivot_views
           COMMAND sh -c "rm -rf '${_out}/scripted-wide-pivot' && '$<TARGET_FILE:uvp-sim>' --autonomy scripted-wide-pivot --quiet --seed 1 --out '${_out}/scripted-wide-pivot' && '$<TARGET_FILE:check_run>' metrics '${_out}/scripted-wide-pivot/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98 --min-views 0.90")
  set_tests_properties(sim_scripted_pivot_views sim_scripted_wide_pivot_views PROPERTIES LABELS sim TIMEOUT 120)

  # Assertions on run outputs (metrics.json keys, label grids cell by cell).
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(check_run check_run.cpp)
  target_link_libraries(check_run PRIVATE nlohmann_json::nlohmann_json uvp_host_flags)
  set_target_properties(check_run PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

  # uvp-bench runs end to end on a short budget (0.05 s per measurement, about a second in
  # all): every figure finite, the map keys issue 3 names there, and no heap allocation in any
  # measured section (map.heap_allocs, cycle.full_nodes_heap_allocs, memory.*). The figures
  # themselves are read by people, never asserted.
  if(TARGET uvp-bench)
    add_test(NAME bench_runs_without_heap_use
             COMMAND sh -c "mkdir -p '${_out}' && '$<TARGET_FILE:uvp-bench>' --seconds 0.05 > '${_out}/bench.json' && '$<TARGET_FILE:check_run>' bench '${_out}/bench.json'")
    set_tests_properties(bench_runs_without_heap_use PROPERTIES LABELS bench TIMEOUT 120)
  endif()

  # (a) The firmware flies the single block in-process (issue 7): complete, no collision,
  # coverage >= 0.95 from ground truth. A few seconds of wall time.
  add_test(NAME sim_mission_single_block
           COMMAND sh -c "rm -rf '${_out}/mission' && '$<TARGET_FILE:uvp-sim>' --quiet --seed 1 --out '${_out}/mission' && '$<TARGET_FILE:check_run>' metrics '${_out}/mission/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.95")
  # (b) Replaying the mission's bus.log through the firmware core reproduces the simulator's
  # final label grid cell by cell (REP-01), and every firmware frame of the recording.
  if(TARGET uvp-replay)
    add_test(NAME sim_replay_reproduces_final_map
             COMMAND sh -c "rm -rf '${_out}/replay-src' '${_out}/replay' && '$<TARGET_FILE:uvp-sim>' --quiet --seed 3 --out '${_out}/replay-src' && '$<TARGET_FILE:uvp-replay>' '${_out}/replay-src/bus.log' --out '${_out}/replay' --quiet && '$<TARGET_FILE:check_run>' same-labels '${_out}/replay-src/snapshot_final.labels.pgm' '${_out}/replay/snapshot_final.labels.pgm' && '$<TARGET_FILE:check_run>' replay-identical '${_out}/replay/replay.json' && test -s '${_out}/replay/map.png' && grep -q '\"final_state\": \"complete\"' '${_out}/replay/replay.json'")
    # Bad input: a missing log exits 2 with one line.
    add_test(NAME sim_replay_bad_input_exit_2
             COMMAND sh -c "mkdir -p '${_out}' && '$<TARGET_FILE:uvp-replay>' '${_out}/no-such.log' --out '${_out}/replay-bad' 2>'${_out}/replay-bad.err'; rc=$?; test $rc -eq 2 && test $(wc -l < '${_out}/replay-bad.err') -eq 1")
    set_tests_properties(sim_replay_reproduces_final_map sim_replay_bad_input_exit_2 PROPERTIES LABELS sim TIMEOUT 120)

    uvp_add_unit_test(test_time_scale_replay test_time_scale_replay.cpp LIBS uvp_replay uvp_exec uvp_hal)
  endif()
  set_tests_properties(sim_mission_single_block PROPERTIES LABELS sim TIMEOUT 120)
endif()

# Soak (issue 8): three simulated hours on a world at the firmware's full grid capacity (400 x 400
# cells, 36 structures), in-process. About a minute of wall time. Asserts zero allocations after
# init, no error counter grown, step time bounded without an upward trend (check_run soak).
if(TARGET uvp-sim)
  add_test(NAME sim_soak_full_capacity_3h
           COMMAND sh -c "rm -rf '${_out}/soak' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/soak-36.yaml' --quiet --seed 1 --max-time 10800 --out '${_out}/soak' ; '$<TARGET_FILE:check_run>' soak '${_out}/soak' --min-hours 3 --max-step-ms 100")
  # RUN_SERIAL: its step-time trend is measured with nothing else running (beside the short
  # tests the first hour's p99 was 11.5 ms and the last's 26.4 ms with firmware that gave 19.6
  # and 16.3 ms alone). COST 150 (its seconds on a 2-core 2.0 GHz machine) makes a fresh tree,
  # which has no timing history, schedule it first.
  set_tests_properties(sim_soak_full_capacity_3h PROPERTIES LABELS "sim;soak" TIMEOUT 600 COST 150
                       RUN_SERIAL TRUE)
endif()

# MIS-14 / VIEW-25: on the harbor, seed 1, the south end face of the north-south quay is seen by
# the sonar only at grazing angles and mapped one cell away from its frontier; without the
# end-game frontier the mission ended "complete" with it never looked at (coverage 0.979).
if(TARGET uvp-sim)
  add_test(NAME sim_harbor_end_face
           COMMAND sh -c "rm -rf '${_out}/harbor-end-face' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/harbor.yaml' --quiet --seed 1 --out '${_out}/harbor-end-face' && '$<TARGET_FILE:check_run>' metrics '${_out}/harbor-end-face/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98")
  set_tests_properties(sim_harbor_end_face PROPERTIES LABELS sim TIMEOUT 300)
endif()

# Face runs (MIS-18, firmware/core/mission/sdd.md): single-block, seed 1, default noise, views
# within 5 deg >= 0.85 (1.000 measured with the inspection pass, MIS-31; 0.93 before it; 0.49
# flying viewpoint to viewpoint). Harsh harbor, seed 3:
# a corner viewpoint whose run passed 2.5 m from it was chosen again after every run, for ever
# (timeout at 3279 s); since a viewpoint is not flown to again after its run, the mission ends by
# itself.
if(TARGET uvp-sim)
  add_test(NAME sim_face_runs_views
           COMMAND sh -c "rm -rf '${_out}/face-runs' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/single-block.yaml' --quiet --seed 1 --out '${_out}/face-runs' && '$<TARGET_FILE:check_run>' metrics '${_out}/face-runs/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98 --min-views 0.85")
  add_test(NAME sim_harbor_harsh_no_repeated_run
           COMMAND sh -c "rm -rf '${_out}/harbor-repeat' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/harbor.yaml' --quiet --noise harsh --seed 3 --out '${_out}/harbor-repeat' && '$<TARGET_FILE:check_run>' metrics '${_out}/harbor-repeat/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98")
  # Pivot transits: single-block seed 6 reaches views >= 0.90 (0.946 measured with MIS-31's
  # pass, 1.000 before it; 0.709 with an RRT* path to every run's entry, which
  # rounded two faces within camera range).
  add_test(NAME sim_pivot_transit_views
           COMMAND sh -c "rm -rf '${_out}/pivot-transit' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/single-block.yaml' --quiet --seed 6 --out '${_out}/pivot-transit' && '$<TARGET_FILE:check_run>' metrics '${_out}/pivot-transit/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98 --min-views 0.90")
  # A viewpoint chosen again inside its own run's line turns tabu without a second flight:
  # blocks4 seed 20 drops two and reaches views >= 0.90 (0.956 measured). Seed 6 was the rule's
  # own measurement (0.926; 0.834 when the repeats were flown to on their own, RRT* paths into
  # the gaps between the blocks); seed 15 took over on the camera-aware planner's courses
  # (PLAN-24), and seed 20 on the inspection pass's (MIS-31), where seed 15 drops none.
  add_test(NAME sim_run_repeat_dropped_views
           COMMAND sh -c "rm -rf '${_out}/run-repeat' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/blocks4.yaml' --quiet --seed 20 --out '${_out}/run-repeat' && grep -Eq '\"run_repeats_dropped\": *[1-9]' '${_out}/run-repeat/autonomy.json' && '$<TARGET_FILE:check_run>' metrics '${_out}/run-repeat/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98 --min-views 0.90")
  # MIS-19: a run whose line was cut at its start (the quay's reflex corner) is entered by a turn
  # in place on the line's start: harbor seed 36 flies three and reaches views >= 0.90 (0.963
  # measured with MIS-31's pass, 0.952 with the turn off, --tune run_pivot_turn_rad=4; at the
  # transit speed 0.924 against 0.887, where the vehicle rounds the corner onto the line and
  # converges on it at a few degrees). Seed 1, measured when the rule landed (0.923 against
  # 0.896), ended at 0.897 on the camera-aware planner's courses.
  add_test(NAME sim_harbor_cut_line_pivot_views
           COMMAND sh -c "rm -rf '${_out}/harbor-pivot' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/harbor.yaml' --quiet --seed 36 --out '${_out}/harbor-pivot' && grep -Eq '\"line_start_pivots\": *[1-9]' '${_out}/harbor-pivot/autonomy.json' && '$<TARGET_FILE:check_run>' metrics '${_out}/harbor-pivot/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98 --min-views 0.90")
  # MIS-19, the other side: on blocks4 a line cut at its start by the neighbouring block across
  # a gap is entered without the turn in place (seed 21: one such line met and refused the turn;
  # `neighbour_cut_lines` counts exactly those refusals). A turn elsewhere in the mission, at a
  # line not cut by a neighbour, is MIS-19's own, so the mission's total of pivots is not
  # asserted (seed 21 flies none). Seed 5, where the rule was found, meets no such line on the
  # inspection pass's courses (MIS-31).
  add_test(NAME sim_blocks4_no_gap_pivots
           COMMAND sh -c "rm -rf '${_out}/blocks4-gaps' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/blocks4.yaml' --quiet --seed 21 --out '${_out}/blocks4-gaps' && grep -Eq '\"neighbour_cut_lines\": *[1-9]' '${_out}/blocks4-gaps/autonomy.json' && '$<TARGET_FILE:check_run>' metrics '${_out}/blocks4-gaps/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98")
  # MIS-23: a face is flown at most max_face_flights (4) times among the last 8 runs. Found on
  # harsh harbor seed 89, which flew the 40 m north quay 8 times, into the time limit, for cells
  # the drift kept turning occupied along it. Since PLAN-26 (a vehicle stopped at the very edge
  # of validity escapes) it completes uncapped, at 2072 s, with none of its targets given up as
  # unreachable (7 before); the cap stays as the guard for a course that
  # re-flies one face. Harsh harbor seed 22 (with the inspection pass, MIS-31) has three targets
  # capped, and ends by itself at coverage 1.000 after 2322 s; without the cap (--tune
  # max_face_flights=0, SIM-19) it flies the face again and takes 2765 s (measured; seed 71,
  # the test's seed before MIS-31, caps none now). The second test runs both and asserts
  # that the uncapped mission records the setting, caps nothing and takes 300 s longer at least:
  # the cap is what shortens it, and --tune reaches the firmware.
  add_test(NAME sim_harbor_harsh_face_flights_capped
           COMMAND sh -c "rm -rf '${_out}/harbor-face-cap' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/harbor.yaml' --quiet --noise harsh --seed 22 --out '${_out}/harbor-face-cap' && grep -Eq '\"face_flights_capped\": *[1-9]' '${_out}/harbor-face-cap/autonomy.json' && '$<TARGET_FILE:check_run>' metrics '${_out}/harbor-face-cap/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98")
  add_test(NAME sim_harbor_harsh_face_flights_uncapped
           COMMAND sh -c "rm -rf '${_out}/harbor-face-uncapped' '${_out}/harbor-face-cap2' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/harbor.yaml' --quiet --noise harsh --seed 22 --out '${_out}/harbor-face-cap2' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/harbor.yaml' --quiet --noise harsh --seed 22 --tune max_face_flights=0 --out '${_out}/harbor-face-uncapped' && grep -Eq '\"max_face_flights\": *0' '${_out}/harbor-face-uncapped/autonomy.json' && grep -Eq '\"face_flights_capped\": *0' '${_out}/harbor-face-uncapped/autonomy.json' && '$<TARGET_FILE:check_run>' metrics '${_out}/harbor-face-uncapped/metrics.json' --max-collisions 0 && capped=$(sed -n 's/.*\"mission_time_s\": *\\([0-9.]*\\).*/\\1/p' '${_out}/harbor-face-cap2/metrics.json') && uncapped=$(sed -n 's/.*\"mission_time_s\": *\\([0-9.]*\\).*/\\1/p' '${_out}/harbor-face-uncapped/metrics.json') && echo \"capped $capped s, uncapped $uncapped s\" && awk -v c=\"$capped\" -v u=\"$uncapped\" 'BEGIN { exit !(c > 0 && u >= c + 300) }'")
  # VIEW-26 (off by default; --tune view.viewed_layer_m=1): camera candidates in a layer beside
  # a viewed face are skipped. Harsh blocks4 seed 100 re-flies faces for the cells drift keeps
  # painting beside them and runs into the time limit (4092 s, coverage 1.000 long before); with
  # the rule it ends by itself (2390 s measured with MIS-31's pass, 2907 s before) and has
  # skipped such candidates.
  add_test(NAME sim_blocks4_harsh_viewed_layer_ends
           COMMAND sh -c "rm -rf '${_out}/blocks4-layer' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/blocks4.yaml' --quiet --noise harsh --seed 100 --tune view.viewed_layer_m=1 --out '${_out}/blocks4-layer' && grep -Eq '\"viewed_layer_skips\": *[1-9]' '${_out}/blocks4-layer/autonomy.json' && '$<TARGET_FILE:check_run>' metrics '${_out}/blocks4-layer/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98")
  # SIM-19: an unknown --tune key is refused (exit 2) with a message that names it.
  add_test(NAME sim_cli_tune_unknown_key_refused
           COMMAND sh -c "'$<TARGET_FILE:uvp-sim>' --quiet --tune nosuch=1 --out '${_out}/tune-refused' 2> '${_out}/tune-refused.err'; test $? -eq 2 && grep -q \"unknown key 'nosuch'\" '${_out}/tune-refused.err'")
  set_tests_properties(sim_face_runs_views sim_harbor_harsh_no_repeated_run sim_pivot_transit_views
                       sim_run_repeat_dropped_views sim_harbor_cut_line_pivot_views
                       sim_blocks4_no_gap_pivots sim_harbor_harsh_face_flights_capped
                       sim_harbor_harsh_face_flights_uncapped sim_cli_tune_unknown_key_refused
                       sim_blocks4_harsh_viewed_layer_ends
                       PROPERTIES LABELS sim TIMEOUT 300)
endif()

# Issue 7's acceptance, as the issue states it: on each sample world, seeds 1 to 10 at default
# noise, every mission ends complete with no collision, coverage >= 0.98 and views within 5 deg
# >= 0.90. Met since MIS-31 (the inspection pass on by default); the lowest views are 0.912 /
# 0.924 / 0.906 (single-block / harbor / blocks4), so a change that costs a seed a little of its
# square flying fails here, on purpose. One campaign per world; about 5 / 15 / 30 s of wall time.
if(TARGET uvp-sim)
  foreach(world single-block harbor blocks4)
    add_test(NAME sim_issue7_${world}_seeds_1_10
             COMMAND sh -c "rm -rf '${_out}/issue7-${world}' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/${world}.yaml' --quiet --seeds 1..10 --out '${_out}/issue7-${world}' && for s in 1 2 3 4 5 6 7 8 9 10; do '$<TARGET_FILE:check_run>' metrics '${_out}/issue7-${world}/seed-'$s'/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.98 --min-views 0.90 || exit 1; done")
    set_tests_properties(sim_issue7_${world}_seeds_1_10 PROPERTIES LABELS sim TIMEOUT 300)
  endforeach()
  set_tests_properties(sim_issue7_blocks4_seeds_1_10 PROPERTIES COST 40)
endif()

# Unseen worlds (issue 4): outlines the method was not tuned on. In-process, seed 1 each: the
# mission ends by itself, no collision, every structure covered (>= 95 % of each outline, which
# metrics.json reports as structures_completed == structures_total) and coverage >= 0.95.
if(TARGET uvp-sim)
  foreach(world unseen-convex-l unseen-concave-u unseen-small-structures unseen-start-near-wall)
    add_test(NAME sim_${world}
             COMMAND sh -c "rm -rf '${_out}/${world}' && '$<TARGET_FILE:uvp-sim>' '${CMAKE_CURRENT_SOURCE_DIR}/worlds/${world}.yaml' --quiet --seed 1 --out '${_out}/${world}' && '$<TARGET_FILE:check_run>' metrics '${_out}/${world}/metrics.json' --end-reason complete --max-collisions 0 --min-coverage 0.95 --all-structures")
    set_tests_properties(sim_${world} PROPERTIES LABELS sim TIMEOUT 300)
  endforeach()
endif()
