#!/usr/bin/env bash
# Cross-builds the firmware unit tests for aarch64 and runs them under qemu-aarch64.
# Usage: run_cross.sh SOURCE_DIR     Exit status: that of ctest in the cross tree.
set -euo pipefail
src=${1:?source dir}
cd "$src"
for tool in aarch64-linux-gnu-g++ qemu-aarch64; do
  command -v "$tool" >/dev/null || { echo "cross: $tool not installed (run toolchain/setup.sh)"; exit 1; }
done
cmake --preset aarch64 >/dev/null
cmake --build --preset aarch64 -j "$(nproc)"
# Proof that the binaries really are aarch64, not host ones.
bin=$(find build-aarch64/tests -maxdepth 1 -type f -executable | head -n 1)
file "$bin" 2>/dev/null | grep -q aarch64 || { echo "cross: $bin is not an aarch64 binary"; exit 1; }
# Two tests at a time under qemu (2 cores): test_plan alone takes about two thirds of the serial
# 180 s on a 2.0 GHz build machine.
ctest --preset aarch64 --no-tests=error -j "$(nproc)"
