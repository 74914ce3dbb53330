#!/bin/sh
# Harness self-test, run inside the guest: CAN interfaces are up and a command's exit status is
# carried (the outer test asserts this script's own status comes back as 0 only when all hold).
set -e
ip link show vcan0 | grep -q 'UP'
ip link show vcan1 | grep -q 'UP'
grep -q '^can ' /proc/modules
grep -q '^vcan ' /proc/modules
set +e
sh -c 'exit 3'
[ $? -eq 3 ] || exit 1
# A frame sent with can-utils reaches candump on the same interface.
candump -n 1 -T 3000 vcan0 > /tmp/selftest.out &
pid=$!
sleep 0.3
cansend vcan0 123#C0FFEE
wait $pid
grep -q '123 *\[3\] *C0 FF EE' /tmp/selftest.out || { cat /tmp/selftest.out; exit 1; }
echo "harness self-test ok"
