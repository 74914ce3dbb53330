#!/bin/sh
# uvp-fw's command line and config errors stop it before start (exit 2) with a message naming
# the option, or the key and line (firmware/exec/sdd.md EXE-20..25). Usage: fw_cli_check.sh UVP_FW
fw="$1"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
fails=0
expect() {  # expect RC PATTERN ARGS...
  rc_want="$1"; pat="$2"; shift 2
  out="$("$fw" "$@" 2>&1)"; rc=$?
  if [ "$rc" -ne "$rc_want" ] || ! printf '%s' "$out" | grep -q -- "$pat"; then
    echo "FAIL: uvp-fw $* -> rc $rc (want $rc_want), output: $out"; fails=$((fails + 1))
  else
    echo "PASS: uvp-fw $* -> rc $rc, '$pat'"
  fi
}
printf 'commander_id = 3\n\nrt_priority = 120\n' > "$dir/range.conf"
printf 'commander_id = 3\nmax_sped_mps = 0.3\n' > "$dir/typo.conf"
printf 'servo_status_timeout_ms = 900\nservo_stall_timeout_ms = 800\n' > "$dir/cross.conf"
printf 'commander_id = 2\nlock_memory = false\n' > "$dir/good.conf"
expect 2 "line 3: key 'rt_priority': value out of the key's range" --can vcan0 --config "$dir/range.conf"
expect 2 "line 2: key 'max_sped_mps': unknown key" --can vcan0 --config "$dir/typo.conf"
expect 2 "key 'servo_stall_timeout_ms': value inconsistent" --can vcan0 --config "$dir/cross.conf"
expect 2 "no-such.conf" --can vcan0 --config "$dir/no-such.conf"
expect 2 "averyveryverylongname0: value too long" --can averyveryverylongname0
expect 2 "--bitrate: unknown option" --can vcan0 --bitrate 500000
expect 2 "required" --config "$dir/good.conf"
expect 0 "usage" --help
expect 0 "self-check: PASS" --self-check --config "$dir/good.conf"
[ "$fails" -eq 0 ]
