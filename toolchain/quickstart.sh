#!/usr/bin/env bash
# The README's two quick-start commands.
#   toolchain/quickstart.sh mission   set up, build, run a simulated inspection mission on the
#                                     built-in world; prints where the figure and metrics are.
#   toolchain/quickstart.sh test      set up, build, run the whole test suite: every CTest label
#                                     (unit, vcan, cross, sim, fuzz) in the default tree, then the
#                                     unit tests under ASan+UBSan, and the tests that run threads
#                                     (label tsan) under TSan.
# Both are idempotent; a second run only rebuilds what changed.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
jobs=$(nproc)

build_default() {
  bash toolchain/setup.sh
  cmake --preset default >/dev/null
  cmake --build --preset default -j "$jobs"
}

case "${1:-}" in
  mission)
    build_default
    out=${UVP_OUT:-out/mission}
    if [ -x build/bin/uvp-sim ]; then
      build/bin/uvp-sim --out "$out"
      echo "mission: figure $out/map.png (and map.svg), metrics $out/metrics.json"
    else
      # Until the simulator exists the main job is the firmware self-check.
      build/bin/uvp-fw --self-check
    fi
    ;;
  test)
    build_default
    ctest --preset default --no-tests=error -j "$jobs"
    # ThreadSanitizer reports races between threads: its tree builds and runs only the tests
    # that start more than one (label tsan), the rest cannot show it anything.
    for preset in asan tsan; do
      echo "== tests under $preset (test preset $preset: labels in CMakePresets.json)"
      cmake --preset "$preset" >/dev/null
      cmake --build --preset "$preset" -j "$jobs"
      ctest --preset "$preset" --no-tests=error -j "$jobs"
    done
    ;;
  *)
    echo "usage: toolchain/quickstart.sh mission|test" >&2
    exit 2
    ;;
esac
