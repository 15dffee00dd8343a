#!/usr/bin/env bash
# The tracker's cost in instructions per frame at 320x240, independent of the
# machine (docs/cross.md#cost), and the frame rate it implies on a Cortex-A72
# at 1.5 GHz (Raspberry Pi 4).
#
# The driver is `eigentrack track` on the demo's clip (CMU 131_01, walking,
# 320x240, the demo's settings), run for N and for 2N frames; the difference
# divided by N is the cost of one frame with the set-up (loading, learning
# the joint limits, the first frame) taken out, reading the Y4M frame and
# writing the BVH frame included, as eigentrackd would.
#   - host (x86-64 release build): valgrind --tool=callgrind, which also
#     gives the instructions inside GradientTracker::track alone;
#   - aarch64 (build/aarch64): qemu-aarch64 with an instruction-counting
#     plugin (toolchains/qemu/insn_count.c; Debian ships none).
# The table goes to stdout and to out/cross/callgrind.md.
#
#   tools/scripts/callgrind.sh [--frames N] [--ipc X]   (or: cross.sh callgrind ...)
#     --frames N   frames of the shorter run (default 30)
#     --ipc X      instructions per cycle assumed for the Cortex-A72 (default 1.0)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
host_build="${EIGENTRACK_BUILD:-$root/build/release}"
target_build="$root/build/aarch64"
out="$root/out/cross/callgrind"
frames=30
ipc=1.0
clock_ghz=1.5
while [ $# -gt 0 ]; do
    case "$1" in
        --frames) frames="$2"; shift 2 ;;
        --ipc) ipc="$2"; shift 2 ;;
        -h | --help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "callgrind: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
[[ "$frames" =~ ^[1-9][0-9]*$ ]] || { echo "callgrind: --frames must be a positive integer" >&2; exit 2; }

source "$root/tools/scripts/setup-cross.sh"
if [ ! -x "$host_build/tools/eigentrack" ]; then
    cmake -S "$root" -B "$host_build" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$host_build" -j2 --target eigentrack >/dev/null
host="$host_build/tools/eigentrack"
if [ ! -f "$target_build/CMakeCache.txt" ]; then (cd "$root" && cmake --preset aarch64 >/dev/null); fi
cmake --build "$target_build" -j2 --target eigentrack >/dev/null
target="$target_build/tools/eigentrack"

mkdir -p "$out"
plugin="$out/insn_count.so"
if [ ! -f "$plugin" ] || [ "$root/toolchains/qemu/insn_count.c" -nt "$plugin" ]; then
    gcc -shared -fPIC -O2 -o "$plugin" "$root/toolchains/qemu/insn_count.c"
fi

data="$root/data/cmu"
sequence="$out/walk-320x240"
long=$((2 * frames))
seconds=$(awk -v n="$long" 'BEGIN { printf "%.3f", (n + 1) / 30 }')
if [ ! -f "$sequence/truth.bvh" ] || [ "$host" -nt "$sequence/truth.bvh" ] ||
    [ "$(sed -n 's/^Frames: *//p' "$sequence/truth.bvh")" -le "$long" ]; then
    "$host" render --motion "$data/131_01.bvh" --shape "$data/shape.json" --out "$sequence" \
        --width 320 --height 240 --fps 30 --seconds "$seconds" 2>/dev/null
fi
track=(track --sequence "$sequence" --fixed LHipJoint,RHipJoint --quiet
       --limits-from "$data/131_02.bvh" --limits-from "$data/131_03.bvh")

# Host: total instructions (Ir) and those inside GradientTracker::track.
host_run() {
    local n="$1" file="$out/callgrind-host-$1.out"
    valgrind --tool=callgrind --callgrind-out-file="$file" "$host" "${track[@]}" --max-frames "$n" \
        --out "$out/host-$n.bvh" >/dev/null 2>"$out/valgrind-host-$n.log"
    local total inside
    total=$(sed -n 's/^summary: *//p' "$file")
    inside=$(callgrind_annotate --inclusive=yes --threshold=100 "$file" 2>/dev/null |
        awk '/eigentrack::GradientTracker::track\(/ && !done { gsub(",", "", $1); print $1; done = 1 }')
    echo "$total ${inside:-0}"
}
target_run() {
    local n="$1"
    qemu-aarch64 -L /usr/aarch64-linux-gnu -plugin "$plugin" "$target" "${track[@]}" --max-frames "$n" \
        --out "$out/aarch64-$n.bvh" 2>&1 >/dev/null | sed -n 's/^guest instructions: //p'
}

echo "callgrind: host, $frames and $long frames under valgrind..." >&2
read -r host_short host_short_track < <(host_run "$frames")
read -r host_long host_long_track < <(host_run "$long")
echo "callgrind: aarch64, $frames and $long frames under qemu..." >&2
target_short=$(target_run "$frames")
target_long=$(target_run "$long")
for v in "$host_short" "$host_long" "$target_short" "$target_long"; do
    [[ "$v" =~ ^[0-9]+$ ]] || { echo "callgrind: a run gave no instruction count (see $out)" >&2; exit 1; }
done

# Per-frame exclusive cost of each function: its count in the long run
# minus that in the short run, over N.
function_costs() {
    callgrind_annotate --threshold=99 "$out/callgrind-host-$1.out" 2>/dev/null |
        awk '/^ *[0-9,]+ \( *[0-9.]+%\) / && !/PROGRAM TOTALS/ {
            c = $1; gsub(",", "", c); s = $0; sub(/^[^)]*\) +/, "", s); sub(/\(.*/, "", s); sub(/^[^:]*:/, "", s)
            print c "\t" s }'
}
top_functions() {
    awk -F'\t' -v n="$frames" 'NR == FNR { short[$2] = $1; next }
        { d = ($1 - short[$2]) / n; if (d > 0) printf "%.0f\t%s\n", d, $2 }' \
        <(function_costs "$frames") <(function_costs "$long") | sort -g -r | head -n 8 |
        awk -F'\t' '{ printf "| `%s` | %.1f M |\n", $2, $1 / 1e6 }'
}
per_frame() { awk -v a="$1" -v b="$2" -v n="$frames" 'BEGIN { printf "%.0f", (b - a) / n }'; }
host_frame=$(per_frame "$host_short" "$host_long")
host_track_frame=$(per_frame "$host_short_track" "$host_long_track")
target_frame=$(per_frame "$target_short" "$target_long")
millions() { awk -v x="$1" 'BEGIN { printf "%.1f M", x / 1e6 }'; }
fps() { awk -v i="$1" -v ipc="$2" -v ghz="$clock_ghz" 'BEGIN { printf "%.0f", ghz * 1e9 * ipc / i }'; }
estimate=$(fps "$target_frame" "$ipc")
verdict="met"
[ "$estimate" -ge 60 ] || verdict="NOT met"

report="$out/../callgrind.md"
{
    echo "| instructions per tracked frame, 320x240, CMU 131_01 walk, frames $((frames + 1))-$long | |"
    echo "| --- | ---: |"
    echo "| host x86-64 (release), whole frame: read, track, write (callgrind) | $(millions "$host_frame") |"
    echo "| host x86-64, inside GradientTracker::track only (callgrind) | $(millions "$host_track_frame") |"
    echo "| aarch64 (-mcpu=cortex-a72), whole frame (qemu + insn_count plugin) | $(millions "$target_frame") |"
    echo "| Cortex-A72 @ $clock_ghz GHz, IPC 0.7 / 1.0 / 1.5 | $(fps "$target_frame" 0.7) / $(fps "$target_frame" 1.0) / $(fps "$target_frame" 1.5) fps |"
    echo "| estimate at the assumed IPC $ipc (target: 60 fps) | $estimate fps: $verdict |"
    echo
    echo "| host: the most expensive functions per frame (own instructions, callgrind) | |"
    echo "| --- | ---: |"
    top_functions
} | tee "$report"
echo "callgrind: table in $(cd "$out/.." && pwd)/callgrind.md; raw counts: host $host_short / $host_long, aarch64 $target_short / $target_long" >&2
