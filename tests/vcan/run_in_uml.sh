#!/usr/bin/env bash
# Runs one test command inside user-mode Linux with real kernel CAN (vcan0 and vcan1 up) and
# carries its output and exit status back to the caller (CTest).
#
#   run_in_uml.sh --job DIR [--timeout SECONDS] [--shim LIB] [--cwd DIR] -- COMMAND [ARGS...]
#
# Why: the build machines' kernel has no CAN (../shared/MACHINE-NOTES.md); Debian's
# user-mode-linux kernel ships the CAN modules and boots in a few seconds on the host's own root
# file system (hostfs), so the host's test binaries and can-utils run unchanged inside it.
#
# Exit status: the command's own status when it ran. When the harness cannot run it (no
# linux.uml, no modules, boot failure, hang) the status is 1 with a message saying why, unless
# UVP_VCAN_ALLOW_SKIP=1 is set: then it is 77, which CTest reports as "skipped"
# (SKIP_RETURN_CODE). A hung guest is killed after --timeout seconds (whole process group),
# so no UML process outlives the harness.
set -u

job="" timeout_s=50 shim="" cwd="$PWD"
while [ $# -gt 0 ]; do
  case "$1" in
    --job) job="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --shim) shim="$2"; shift 2 ;;
    --cwd) cwd="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "run_in_uml: unknown option $1" >&2; exit 2 ;;
  esac
done
[ $# -gt 0 ] || { echo "run_in_uml: no command given" >&2; exit 2; }
[ -n "$job" ] || { echo "run_in_uml: --job DIR is required" >&2; exit 2; }

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
init="$here/uml_init.sh"
uml="${UVP_UML_KERNEL:-/usr/bin/linux.uml}"

cannot_run() {
  echo "run_in_uml: CANNOT RUN the vcan test: $*" >&2
  if [ "${UVP_VCAN_ALLOW_SKIP:-0}" = "1" ]; then
    echo "run_in_uml: UVP_VCAN_ALLOW_SKIP=1, reporting the test as skipped" >&2
    exit 77
  fi
  echo "run_in_uml: (set UVP_VCAN_ALLOW_SKIP=1 to skip instead of failing)" >&2
  exit 1
}

[ -x "$uml" ] || cannot_run "$uml not found (install the user-mode-linux package: toolchain/setup.sh)"
[ -x "$init" ] || cannot_run "guest init script $init missing or not executable"
ver="$("$uml" --version 2>/dev/null | tail -n 1 | tr -d '[:space:]')"
[ -n "$ver" ] && [ -d "/usr/lib/uml/modules/$ver/kernel/net/can" ] ||
  cannot_run "no CAN modules for UML kernel '$ver' under /usr/lib/uml/modules"

# The job directory must be visible to the guest at the same path (hostfs root = host root).
job="$(mkdir -p "$job" && cd "$job" && pwd)" || cannot_run "cannot create job directory"
rm -f "$job/status" "$job/status.tmp" "$job/output" "$job/setup" "$job/console.log"
# Quote every argument so the guest's sh -c sees exactly this argv.
printf '%q ' "$@" > "$job/cmd"
printf '%s' "$cwd" > "$job/cwd"

# UML backs guest memory with a file in TMPDIR: give it a private scratch directory, on tmpfs
# (/dev/shm) when that has room for the 256 MB guest, else in TMPDIR.
scratch_base="${TMPDIR:-/tmp}"
shm_free_kb="$(df -Pk /dev/shm 2>/dev/null | awk 'NR==2 {print $4}')"
if [ -w /dev/shm ] && [ "${shm_free_kb:-0}" -gt 400000 ] 2>/dev/null; then scratch_base=/dev/shm; fi
scratch="$(mktemp -d "$scratch_base/uvp-uml.XXXXXX")" || cannot_run "cannot create a scratch directory"
uml_pid=""
cleanup() {
  if [ -n "$uml_pid" ] && kill -0 "$uml_pid" 2>/dev/null; then
    kill -KILL -- "-$uml_pid" 2>/dev/null || kill -KILL "$uml_pid" 2>/dev/null
    wait "$uml_pid" 2>/dev/null
  fi
  rm -rf "$scratch"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

preload=""
if [ -n "$shim" ]; then
  [ -f "$shim" ] || cannot_run "ptrace shim $shim missing (build target uvp_uml_xstate_shim)"
  preload="$shim"
fi

start=$(date +%s.%N)
# setsid: UML forks helper processes; its own process group lets us kill all of them at once.
TMPDIR="$scratch" LD_PRELOAD="$preload" setsid "$uml" \
  mem=256M root=/dev/root rootfstype=hostfs rootflags=/ rw \
  init="$init" con0=null,fd:1 con=null uvp_job="$job" \
  > "$job/console.log" 2>&1 < /dev/null &
uml_pid=$!

deadline=$(( $(date +%s) + timeout_s ))
while kill -0 "$uml_pid" 2>/dev/null; do
  if [ "$(date +%s)" -ge "$deadline" ]; then
    kill -KILL -- "-$uml_pid" 2>/dev/null || kill -KILL "$uml_pid" 2>/dev/null
    wait "$uml_pid" 2>/dev/null
    uml_pid=""
    [ -f "$job/output" ] && { echo "--- output so far:"; cat "$job/output"; }
    echo "run_in_uml: guest killed after ${timeout_s} s (hang); console tail:" >&2
    tail -n 20 "$job/console.log" >&2
    exit 1
  fi
  sleep 0.2
done
wait "$uml_pid" 2>/dev/null
# Helpers of a guest that died badly may outlive the kernel process: end its whole group.
kill -KILL -- "-$uml_pid" 2>/dev/null
uml_pid=""
elapsed=$(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN{printf "%.1f", e-s}')

if [ ! -f "$job/status" ]; then
  echo "run_in_uml: the guest did not report a result (boot or set-up failure) after ${elapsed} s" >&2
  [ -f "$job/setup" ] && { echo "--- guest set-up log:" >&2; cat "$job/setup" >&2; }
  echo "--- console tail:" >&2
  grep -v '^ *\[<' "$job/console.log" | tail -n 25 >&2
  if grep -q 'ptrace set fp regs failed' "$job/console.log"; then
    echo "run_in_uml: hint: this host's XSAVE area is larger than UML 6.1 handles; pass --shim" >&2
  fi
  cannot_run "guest produced no status"
fi
if grep -q 'failed' "$job/setup" 2>/dev/null && grep -q '^uml_init:' "$job/setup"; then
  echo "--- guest set-up problems:" >&2
  grep '^uml_init:' "$job/setup" >&2
fi

status="$(cat "$job/status")"
cat "$job/output"
echo "run_in_uml: guest ran the test in ${elapsed} s (kernel $ver), exit status $status"
case "$status" in
  ''|*[!0-9]*) cannot_run "unreadable status '$status'" ;;
esac
exit "$status"
