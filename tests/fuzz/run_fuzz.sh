#!/usr/bin/env bash
# Builds the fuzz tree (clang 14, libFuzzer, ASan+UBSan) and runs every target for N seconds over
# its seed corpus, FUZZ_JOBS targets at a time (default 2: the build machines have 2 cores).
# Prints executions per target; exits non-zero if any target crashed, leaked, hit a sanitizer
# report or an invariant (UVP_FUZZ_CHECK), or has no seed corpus.
# Usage: run_fuzz.sh SOURCE_DIR SECONDS_PER_TARGET [WORK_DIR]
#   FUZZ_JOBS=N        targets run at the same time (default 2)
#   FUZZ_TARGETS="a b" only these targets (names without the fuzz_ prefix)
# Findings are written as WORK_DIR/fuzz_<name>-crash-* (etc.); reproduce one with
#   build-fuzz/fuzz/fuzz_<name> FILE   (UVP_FUZZ_DEBUG=1 prints what the input did).
set -euo pipefail
src=${1:?source dir}
secs=${2:-15}
jobs=${FUZZ_JOBS:-2}
cd "$src"
command -v clang++-14 >/dev/null || { echo "fuzz: clang++-14 not installed (run toolchain/setup.sh)"; exit 1; }
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$(nproc)"
work=${3:-build-fuzz/work}
# UBSan reports are recoverable in this build (the preset does not pass -fno-sanitize-recover):
# make every one of them fatal so libFuzzer records the input. ASan aborts by itself.
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"

mkdir -p "$work"
shopt -s nullglob
targets=(build-fuzz/fuzz/fuzz_*)
[ ${#targets[@]} -gt 0 ] || { echo "fuzz: no targets built"; exit 1; }

# One target: its live corpus grows in WORK_DIR/<name>/, the checked-in seeds are read only.
run_one() {
  local bin=$1 name short seeds live log
  name=$(basename "$bin"); short=${name#fuzz_}
  seeds=tests/fuzz/corpus/$short
  log="$work/$name.log"
  if [ ! -d "$seeds" ]; then
    echo "fuzz: $name has no seed corpus at $seeds" >"$work/$name.result"
    return 1
  fi
  live="$work/$short"; mkdir -p "$live"
  if "$bin" -max_total_time="$secs" -timeout=60 -print_final_stats=1 \
       -artifact_prefix="$work/$name-" "$live" "$seeds" >"$log" 2>&1; then
    local execs
    execs=$(grep -m1 -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$' || echo "?")
    echo "fuzz: $name ok, $execs executions in ${secs}s" >"$work/$name.result"
    return 0
  fi
  { echo "fuzz: $name FAILED (log $log):"; tail -n 30 "$log"; } >"$work/$name.result"
  return 1
}

selected=()
for bin in "${targets[@]}"; do
  short=$(basename "$bin"); short=${short#fuzz_}
  if [ -n "${FUZZ_TARGETS:-}" ] && [[ " $FUZZ_TARGETS " != *" $short "* ]]; then continue; fi
  selected+=("$bin")
done

# The verdict comes from each target's result file (not from wait's status, which `wait -n`
# may already have consumed).
for bin in "${selected[@]}"; do rm -f "$work/$(basename "$bin").result"; done
for bin in "${selected[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do
    wait -n || true
  done
  run_one "$bin" &
done
wait || true
status=0
for bin in "${selected[@]}"; do
  result="$work/$(basename "$bin").result"
  if [ -f "$result" ]; then cat "$result"; else echo "fuzz: $(basename "$bin") gave no result"; fi
  grep -q "^fuzz: $(basename "$bin") ok," "$result" 2>/dev/null || status=1
done
exit $status
