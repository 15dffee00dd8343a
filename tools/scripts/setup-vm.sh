#!/usr/bin/env bash
# Prepares the virtual-camera tests (tests/vm, docs/hal.md): Debian's own
# kernel booted under qemu-system-x86_64 with the kernel's virtual capture
# drivers, vivid (V4L2) and vimc (libcamera's test camera, built out of tree
# because Debian's kernel leaves it out).
#
# Sourced by setup.sh before the build, or run on its own. Idempotent: the
# packages are installed once, the kernel, the modules and the busybox
# initramfs are cached in $EIGENTRACK_VM_CACHE (default build/vm-cache),
# and a second run that finds them does nothing but check them (about a
# second). A step that fails says so loudly, on stderr and in
# $EIGENTRACK_VM_CACHE/FAILED, which the VM tests print as their failure;
# the rest of the build and the other tests go on.
#
#   EIGENTRACK_VM_CACHE=DIR   where to cache (default build/vm-cache)
#   EIGENTRACK_VM_SKIP=1      prepare nothing (the VM tests then fail saying so)

source "$(dirname "${BASH_SOURCE[0]}")/lib/packages.sh"

eigentrack_vm_setup() {
    local root cache
    root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
    cache="${EIGENTRACK_VM_CACHE:-$root/build/vm-cache}"
    mkdir -p "$cache"
    rm -f "$cache/FAILED"
    if [ "${EIGENTRACK_VM_SKIP:-0}" = 1 ]; then
        echo "EIGENTRACK_VM_SKIP=1: the virtual-camera tests were not prepared" >"$cache/FAILED"
        echo "setup-vm: skipped (EIGENTRACK_VM_SKIP=1)" >&2
        return 0
    fi
    local log="$cache/setup.log"
    : >"$log"

    vm_fail() {
        {
            echo "setup-vm: FAILED: $*"
            echo "setup-vm: the virtual-camera tests (ctest -L vm) will fail; log: $log"
        } >&2
        echo "setup-vm failed: $* (log: $log)" >"$cache/FAILED"
        return 1
    }

    local sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi

    # The kernel: whatever linux-image-amd64 points at today, so that its
    # headers and source are in the archive too.
    local kver
    kver="$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/.*Depends: linux-image-\(6\.1\.[0-9-]*-amd64\)$/\1/p' | head -n 1)"
    if [ -z "$kver" ]; then
        $sudo apt-get update -qq >>"$log" 2>&1 || true
        kver="$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/.*Depends: linux-image-\(6\.1\.[0-9-]*-amd64\)$/\1/p' | head -n 1)"
    fi
    [ -n "$kver" ] || { vm_fail "apt-cache knows no linux-image-6.1.0-*-amd64 (apt-get update?)"; return 0; }

    local packages=(qemu-system-x86 busybox-static cpio kmod xz-utils libcamera-dev libcamera-ipa
                    "linux-headers-$kver" gcc make)
    local missing=()
    mapfile -t missing < <(missing_packages "${packages[@]}")
    if [ ${#missing[@]} -gt 0 ]; then
        echo "setup-vm: installing ${missing[*]}" >&2
        if ! { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq \
            --no-install-recommends "${missing[@]}"; } >>"$log" 2>&1; then
            vm_fail "apt-get install ${missing[*]}"
            return 0
        fi
    fi

    # Kernel image and modules, unpacked (not installed).
    local kroot="$cache/kernel-$kver"
    if [ ! -f "$kroot/done" ]; then
        echo "setup-vm: unpacking linux-image-$kver" >&2
        rm -rf "$kroot" && mkdir -p "$kroot/debs"
        if ! { (cd "$kroot/debs" && apt-get download "linux-image-$kver") &&
               dpkg -x "$kroot"/debs/linux-image-"$kver"_*.deb "$kroot/root" &&
               depmod -b "$kroot/root" "$kver"; } >>"$log" 2>&1; then
            vm_fail "download/unpack of linux-image-$kver"
            return 0
        fi
        rm -rf "$kroot/debs"
        touch "$kroot/done"
    fi
    local modules="$kroot/root/lib/modules/$kver"

    # vimc, out of tree: its folder from linux-source-6.1, built against
    # the headers of the same kernel.
    local vimc="$cache/vimc-$kver"
    if [ ! -f "$vimc/done" ]; then
        echo "setup-vm: building vimc.ko for $kver" >&2
        rm -rf "$vimc" && mkdir -p "$vimc/debs"
        local srcver="${kver%-amd64}"
        srcver="${srcver%%-*}"  # 6.1.0
        if ! { (cd "$vimc/debs" && apt-get download linux-source-6.1) &&
               dpkg -x "$vimc"/debs/linux-source-6.1_*.deb "$vimc/pkg" &&
               tar -xJf "$vimc"/pkg/usr/src/linux-source-6.1.tar.xz -C "$vimc" \
                   linux-source-6.1/drivers/media/test-drivers/vimc &&
               make -C "/lib/modules/$kver/build" M="$vimc/linux-source-6.1/drivers/media/test-drivers/vimc" \
                   CONFIG_VIDEO_VIMC=m modules; } >>"$log" 2>&1; then
            vm_fail "building vimc.ko (linux-source-6.1 against linux-headers-$kver)"
            return 0
        fi
        cp "$vimc/linux-source-6.1/drivers/media/test-drivers/vimc/vimc.ko" "$vimc/vimc.ko"
        rm -rf "$vimc/debs" "$vimc/pkg" "$vimc/linux-source-6.1"
        touch "$vimc/done"
    fi

    # Base initramfs per driver: static busybox, /init, the driver and its
    # dependencies in load order. The tests append their program to it.
    local driver
    for driver in vivid vimc; do
        local base="$cache/$driver-base.cpio"
        if [ -f "$base" ] && [ "$base" -nt "$root/tests/vm/init.sh" ] && [ "$base" -nt "$kroot/done" ]; then continue; fi
        echo "setup-vm: building the $driver initramfs" >&2
        local tree="$cache/$driver-tree"
        rm -rf "$tree" && mkdir -p "$tree"/{bin,dev,proc,sys,tmp,run,etc,lib/modules}
        cp /bin/busybox "$tree/bin/busybox"
        cp "$root/tests/vm/init.sh" "$tree/init"
        chmod 755 "$tree/init"
        # The driver and what it needs, in load order: for each module it
        # depends on (modinfo), that module's own dependencies from
        # modules.dep (listed last-needed-first), then the module.
        local ko="$modules/kernel/drivers/media/test-drivers/vivid/vivid.ko"
        if [ "$driver" = vimc ]; then ko="$vimc/vimc.ko"; fi
        local order=() dep path line entry
        for dep in $(modinfo -F depends "$ko" | tr ',' ' '); do
            line="$(grep -E "/${dep//-/[-_]}\.ko:" "$modules/modules.dep" | head -n 1)"
            [ -n "$line" ] || { vm_fail "$dep (needed by $(basename "$ko")) is not in $modules/modules.dep"; return 0; }
            for path in $(echo "${line#*:}" | tr ' ' '\n' | grep . | tac) "${line%%:*}"; do
                for entry in "${order[@]}"; do [ "$entry" = "$path" ] && continue 2; done
                order+=("$path")
            done
        done
        : >"$tree/etc/modules"
        for path in "${order[@]}"; do
            cp "$modules/$path" "$tree/lib/modules/"
            basename "$path" >>"$tree/etc/modules"
        done
        cp "$ko" "$tree/lib/modules/"
        basename "$ko" >>"$tree/etc/modules"
        if ! (cd "$tree" && find . | LC_ALL=C sort | cpio -o -H newc --quiet >"$base.tmp") 2>>"$log"; then
            vm_fail "cpio of the $driver initramfs"
            return 0
        fi
        mv "$base.tmp" "$base"
        rm -rf "$tree"
    done
    cp "$kroot/root/boot/vmlinuz-$kver" "$cache/vmlinuz"
    echo "$kver" >"$cache/kernel-version"
    echo "setup-vm: ready ($kver, cache $cache)" >&2
}

eigentrack_vm_setup || true
unset -f eigentrack_vm_setup vm_fail
