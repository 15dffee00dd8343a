#!/usr/bin/env bash
# Boots Debian's kernel under qemu-system-x86_64 (software emulation) with a
# virtual capture driver and runs a probe program in it; its output comes
# back over the serial console. Exit status: the probe's.
#
#   run-vm.sh CACHE DRIVER PROBE [PROBE ARGS...]
#
# CACHE is what tools/scripts/setup-vm.sh prepared (kernel, base initramfs
# per DRIVER: vivid or vimc). A dynamically linked PROBE brings its shared
# libraries (and, for libcamera, its IPA modules) into the initramfs.
# EIGENTRACK_VM_ENV='export NAME=value ...' is run in the VM before the
# probe (for example LIBCAMERA_LOG_LEVELS=*:DEBUG).
set -euo pipefail
cache="$1" driver="$2" probe="$3"
shift 3
if [ -f "$cache/FAILED" ]; then
    echo "run-vm: the VM was not prepared: $(cat "$cache/FAILED")" >&2
    exit 1
fi
for f in "$cache/vmlinuz" "$cache/$driver-base.cpio"; do
    [ -f "$f" ] || { echo "run-vm: $f is missing: run tools/scripts/setup-vm.sh" >&2; exit 1; }
done
command -v qemu-system-x86_64 >/dev/null || { echo "run-vm: qemu-system-x86_64 is not installed (setup-vm.sh)" >&2; exit 1; }

work="$(mktemp -d "${TMPDIR:-/tmp}/eigentrack-vm-$driver-XXXXXX")"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/tree/test"
cp "$probe" "$work/tree/test/probe"
echo "$*" >"$work/tree/test/args"
echo "${EIGENTRACK_VM_ENV:-}" >"$work/tree/test/env"
# Shared libraries, the loader and (for libcamera) the IPA modules and proxies.
copy_with_libraries() {
    local file lib
    for file in "$@"; do
        mkdir -p "$work/tree$(dirname "$file")"
        cp -L "$file" "$work/tree$file"
        for lib in $(ldd "$file" 2>/dev/null | grep -o '/[^ ]*' || true); do
            [ -f "$work/tree$lib" ] && continue
            mkdir -p "$work/tree$(dirname "$lib")"
            cp -L "$lib" "$work/tree$lib"
        done
    done
}
if ldd "$probe" >/dev/null 2>&1; then
    copy_with_libraries "$probe"
    ipa=/usr/lib/x86_64-linux-gnu/libcamera
    # (Not `ldd | grep -q`: with pipefail, grep quitting early fails the pipe.)
    if [[ "$(ldd "$probe")" == *libcamera* ]] && [ -d "$ipa" ]; then
        copy_with_libraries "$ipa"/*
        mkdir -p "$work/tree/usr/share"
        [ -d /usr/share/libcamera ] && cp -r /usr/share/libcamera "$work/tree/usr/share/"
    fi
fi
(cd "$work/tree" && find . | LC_ALL=C sort | cpio -o -H newc --quiet) >"$work/overlay.cpio"
# Concatenated newc archives unpack one over the other.
cat "$cache/$driver-base.cpio" "$work/overlay.cpio" >"$work/initrd.cpio"

status=0
timeout "${EIGENTRACK_VM_TIMEOUT:-240}" qemu-system-x86_64 -accel tcg -m 512 -smp 1 -nographic -monitor none \
    -no-reboot -kernel "$cache/vmlinuz" -initrd "$work/initrd.cpio" \
    -append "console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init" </dev/null >"$work/console.log" 2>&1 || status=$?
tr -d '\r' <"$work/console.log"
if [ "$status" -eq 124 ]; then
    echo "run-vm: the VM did not finish within ${EIGENTRACK_VM_TIMEOUT:-240} s" >&2
    exit 1
fi
exit_line="$(tr -d '\r' <"$work/console.log" | sed -n 's/^VM-EXIT: \([0-9]*\)$/\1/p' | tail -n 1)"
if [ -z "$exit_line" ]; then
    echo "run-vm: the probe never reported (qemu status $status)" >&2
    exit 1
fi
exit "$exit_line"
