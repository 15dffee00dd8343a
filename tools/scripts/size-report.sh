#!/usr/bin/env bash
# The size report for firmware users (docs/cross.md#size-report): for one
# cross build (default aarch64; builds it when needed)
#   - the stripped size of eigentrackd, or of the `eigentrack` host program
#     when the firmware has not been built (the report says which);
#   - the stripped size of libeigentrack_core.a and the code and data its
#     objects contribute (text, data, bss);
#   - the program's static RAM: .data + .bss (+ .tdata/.tbss), `size -A`;
#   - the tracker's fixed state, sizeof(GradientTracker), printed by
#     memory_test run under qemu.
# The table goes to stdout and to out/cross/size-ARCH.md.
#
#   tools/scripts/size-report.sh [aarch64 | armhf]   (or: cross.sh size [ARCH])
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
arch="${1:-aarch64}"
case "$arch" in
    aarch64) triplet=aarch64-linux-gnu; qemu=qemu-aarch64 ;;
    armhf) triplet=arm-linux-gnueabihf; qemu=qemu-arm ;;
    *) echo "size-report: unknown architecture '$arch' (aarch64 | armhf)" >&2; exit 2 ;;
esac
build="$root/build/$arch"
out="$root/out/cross"
mkdir -p "$out"

if [ ! -f "$build/CMakeCache.txt" ]; then bash "$root/tools/scripts/cross.sh" build "$arch" >&2; fi
targets=(eigentrack_core memory_test eigentrack)
if [ -f "$root/firmware/CMakeLists.txt" ] && grep -q eigentrackd "$build/Makefile" 2>/dev/null; then
    targets+=(eigentrackd)
fi
cmake --build "$build" -j2 --target "${targets[@]}" >/dev/null

program="$(find "$build/firmware" -maxdepth 2 -type f -name eigentrackd 2>/dev/null | head -n 1)"
program_note="eigentrackd"
if [ -z "$program" ]; then
    program="$build/tools/eigentrack"
    program_note="eigentrack (host program; eigentrackd is not built yet)"
fi
core="$build/core/libeigentrack_core.a"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$triplet-strip" -o "$tmp/program" "$program"
"$triplet-strip" --strip-debug -o "$tmp/core.a" "$core"
bytes() { stat -c %s "$1"; }
kib() { awk -v b="$1" 'BEGIN { printf "%.1f KiB", b / 1024 }'; }
mib() { awk -v b="$1" 'BEGIN { printf "%.2f MiB", b / 1048576 }'; }

# Static RAM: the writable sections that occupy memory at run time.
static_ram=$("$triplet-size" -A "$tmp/program" | awk '$1 ~ /^\.(data|bss|tdata|tbss)$/ { s += $2 } END { print s + 0 }')
data=$("$triplet-size" -A "$tmp/program" | awk '$1 == ".data" { print $2 }')
bss=$("$triplet-size" -A "$tmp/program" | awk '$1 == ".bss" { print $2 }')
# Berkeley totals over the core's objects: text (code + read-only data), data, bss.
read -r core_text core_data core_bss < <("$triplet-size" -t "$core" | awk 'END { print $1, $2, $3 }')

tracker=$("$qemu" -L "/usr/$triplet" "$build/tests/memory_test" \
    --gtest_filter=TrackerMemory.FitsInFourMebibytesAtTheMaximumImageSize |
    awk '$1 == "GradientTracker" && $2 ~ /^[0-9]+$/ { print $2 }')
[ -n "$tracker" ] || { echo "size-report: memory_test printed no GradientTracker size" >&2; exit 1; }

compiler="$("$triplet-g++" --version | head -n 1)"
tuning="$(sed -n 's/^CMAKE_CXX_FLAGS:STRING=//p' "$build/CMakeCache.txt") $(sed -n 's/^CMAKE_CXX_FLAGS_RELEASE:STRING=//p' "$build/CMakeCache.txt")"
report="$out/size-$arch.md"
{
    echo "| $arch ($compiler, $tuning) | bytes | |"
    echo "| --- | ---: | --- |"
    echo "| $program_note, stripped | $(bytes "$tmp/program") | $(kib "$(bytes "$tmp/program")") |"
    echo "| libeigentrack_core.a, stripped of debug information | $(bytes "$tmp/core.a") | $(kib "$(bytes "$tmp/core.a")") |"
    echo "| libeigentrack_core.a objects: text / data / bss | $core_text / $core_data / $core_bss | code and constants $(kib "$core_text") |"
    echo "| static RAM of $(basename "$program"): .data + .bss (size -A) | $static_ram | .data $data, .bss $bss |"
    echo "| tracker's fixed state, sizeof(GradientTracker) at 640×480 capacity | $tracker | $(mib "$tracker") |"
} | tee "$report"
echo "size-report: table in $report" >&2
