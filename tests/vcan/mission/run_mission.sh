#!/bin/sh
# vcan mission (issue 7): uvp-fw and uvp-sim as two processes on vcan0, the real protocol over
# kernel SocketCAN, on the built-in single block, at time scale K (a test aid: both processes
# run on mission time = CLOCK_MONOTONIC * K). Runs inside user-mode Linux (run_in_uml.sh).
#
#   run_mission.sh UVP_SIM UVP_FW CHECK_RUN OUT_DIR K MIN_COVERAGE
#
# Exit 0 when the mission completed with no collision and coverage >= MIN_COVERAGE.
set -u
sim="$1" fw="$2" check="$3" out="$4" k="$5" mincov="$6"
rm -rf "$out" && mkdir -p "$out" || exit 1
# The firmware gets the configuration the simulator's in-process firmware would get.
"$sim" --seed 1 --write-fw-config "$out/fw.conf" || { echo "FAIL writing fw.conf"; exit 1; }
"$fw" --can vcan0 --config "$out/fw.conf" --time-scale "$k" > "$out/fw.log" 2>&1 &
fwpid=$!
start=$(date +%s)
"$sim" --can vcan0 --time-scale "$k" --seed 1 --quiet --out "$out" > "$out/sim.out" 2> "$out/sim.err"
simrc=$?
end=$(date +%s)
kill -TERM "$fwpid" 2>/dev/null
wait "$fwpid"
fwrc=$?
echo "uvp-sim exit $simrc, uvp-fw exit $fwrc, mission wall time $((end - start)) s at time scale $k"
cat "$out/sim.err"
tail -n 2 "$out/fw.log"
[ "$simrc" -eq 0 ] || { echo "FAIL uvp-sim exit status $simrc"; exit 1; }
[ "$fwrc" -eq 0 ] || { echo "FAIL uvp-fw exit status $fwrc"; exit 1; }
test -s "$out/bus.log" && test -s "$out/map.png" || { echo "FAIL bus.log or map.png missing"; exit 1; }
"$check" metrics "$out/metrics.json" --end-reason complete --max-collisions 0 --min-coverage "$mincov"
