#!/bin/busybox sh
# /init of the virtual-camera test VM (tools/scripts/setup-vm.sh builds the
# initramfs, tests/vm/run-vm.sh appends the test program): loads the
# capture driver, runs /test/probe with the arguments in /test/args and
# reports on the serial console. The host test reads "VM-EXIT: <status>".
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mount -t tmpfs tmpfs /run
mount -t tmpfs tmpfs /tmp
for m in $(cat /etc/modules); do
    insmod "/lib/modules/$m" || echo "VM: insmod $m FAILED"
done
# libcamera asks udev about each device; with no udevd here, an empty
# database entry per character device (/sys/dev/char/<major>:<minor>) says
# "initialised, no properties".
mkdir -p /run/udev/data
for dev in /sys/dev/char/*; do
    : >"/run/udev/data/c${dev##*/}"
done
echo "VM: devices: $(ls /dev | grep -E '^(video|media|v4l-subdev)' | tr '\n' ' ')"
cd /test
# Variables for the probe (run-vm.sh writes EIGENTRACK_VM_ENV here).
[ -f /test/env ] && . /test/env
./probe $(cat /test/args)
echo "VM-EXIT: $?"
poweroff -f
