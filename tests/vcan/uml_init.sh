#!/bin/sh
# init (PID 1) of the user-mode Linux guest started by run_in_uml.sh.
#
# The kernel hands unknown command-line parameters to init as environment variables; the
# harness passes uvp_job=<dir>, a directory on the shared (hostfs) file system holding:
#   cmd     the test command (a shell fragment, run with sh -c), written by the harness
#   cwd     the working directory for it
# and receiving:
#   output  the command's stdout and stderr
#   status  its exit status (written last: its presence means "the command ran")
#   setup   the log of the guest set-up below (modules, interfaces)
# Whatever happens, the guest powers off at the end: UML's own exit status carries nothing.
PATH=/usr/sbin:/usr/bin:/sbin:/bin
export PATH

job="${uvp_job:-}"
finish() {
  sync
  poweroff -f
  # Not reached unless poweroff failed; halt the guest the hard way.
  echo o > /proc/sysrq-trigger 2>/dev/null
  exit 0
}
[ -n "$job" ] && [ -d "$job" ] || { echo "uml_init: no uvp_job directory given" ; finish; }

{
  mount -t proc proc /proc
  mount -t sysfs sysfs /sys
  # A private, writable /tmp for the guest (the host's /tmp is shared through hostfs: keep the
  # guest's scratch files off it), unless the job directory itself lives there.
  case "$job" in
    /tmp/*) ;;
    *) mount -t tmpfs tmpfs /tmp ;;
  esac
  mount -t tmpfs tmpfs /run 2>/dev/null
  ver="$(uname -r)"
  moddir="/usr/lib/uml/modules/$ver/kernel"
  for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
    insmod "$moddir/$m" || echo "uml_init: insmod $m failed"
  done
  ip link set lo up
  for i in vcan0 vcan1; do
    ip link add dev "$i" type vcan && ip link set "$i" mtu 72 && ip link set "$i" up || echo "uml_init: $i failed"
  done
  ip -details link show
} > "$job/setup" 2>&1

cd "$(cat "$job/cwd" 2>/dev/null || echo /)" || cd /
sh -c "$(cat "$job/cmd")" > "$job/output" 2>&1 < /dev/null
echo $? > "$job/status.tmp"
mv "$job/status.tmp" "$job/status"
finish
