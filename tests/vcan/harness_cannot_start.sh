#!/bin/sh
# Checks that run_in_uml.sh FAILS (exit 1, with a reason) when it cannot start a guest, and
# reports "skipped" (77) only when UVP_VCAN_ALLOW_SKIP=1 asks for it. Runs on the host, no boot.
here="$(cd "$(dirname "$0")" && pwd)"
job="${1:?usage: harness_cannot_start.sh JOBDIR}"
out="$(UVP_UML_KERNEL=/nonexistent/linux.uml "$here/run_in_uml.sh" --job "$job" -- true 2>&1)"
rc=$?
[ "$rc" -eq 1 ] || { echo "expected exit 1 without a kernel, got $rc: $out"; exit 1; }
echo "$out" | grep -q "CANNOT RUN the vcan test: /nonexistent/linux.uml not found" ||
  { echo "no reason given: $out"; exit 1; }
UVP_VCAN_ALLOW_SKIP=1 UVP_UML_KERNEL=/nonexistent/linux.uml "$here/run_in_uml.sh" --job "$job" -- true >/dev/null 2>&1
rc=$?
[ "$rc" -eq 77 ] || { echo "expected exit 77 with UVP_VCAN_ALLOW_SKIP=1, got $rc"; exit 1; }
echo "harness refuses to pass without a guest: ok"
