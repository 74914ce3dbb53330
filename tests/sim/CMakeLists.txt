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
endif()
