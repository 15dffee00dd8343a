#!/usr/bin/env bash
# Tracking through occlusion, measured (docs/occlusion-benchmark.md): four
# rendered 320x240 sequences of held-out Bandai motion, each with one kind of
# occlusion, tracked with the hidden joints frozen, with the paper's
# completion, with the default and with the per-frame regularised
# completion, and scored against occlusion.json.
#
#   tools/scripts/occlusion-benchmark.sh [--out DIR] [--only NAME] [--no-build]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
out="$root/out/occlusion-benchmark"
only=""
build_first=1
while [ $# -gt 0 ]; do
    case "$1" in
    --out) out=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --no-build) build_first=0; shift ;;
    *) echo "occlusion-benchmark: unknown option $1" >&2; exit 2 ;;
    esac
done
build=${EIGENTRACK_BUILD:-$root/build/release}
if [ ! -x "$build/tools/eigentrack" ]; then
    EIGENTRACK_BUILD=$build source "$root/tools/scripts/setup.sh"
elif [ "$build_first" = 1 ]; then
    cmake --build "$build" -j2 --target eigentrack >/dev/null
fi
bin="$build/tools/eigentrack"
bandai=${EIGENTRACK_SHARED_DATA:-$root/../shared/data}/mocap/bandai-1
if [ ! -d "$bandai" ]; then
    echo "occlusion-benchmark: $bandai is missing (the Bandai data of ../shared)" >&2
    exit 1
fi
mkdir -p "$out"

# The kick is a training clip of data/basis/bandai.etb (its only style is
# "normal"), so it is completed from a basis trained without it.
kick=dataset-1_kick_normal_001.bvh
kick_basis="$out/bandai-without-kick.etb"
if [ ! -f "$kick_basis" ] || [ "$bin" -nt "$kick_basis" ]; then
    grep -v "^$kick\$" "$root/data/split/bandai-train.txt" >"$out/bandai-train-without-kick.txt"
    "$bin" train --list "$out/bandai-train-without-kick.txt" --data "$bandai" --rate 30 --out "$kick_basis" \
        >"$out/train-without-kick.log" 2>&1
fi

# name | clip | render options | reasons that count as hidden | basis
scenarios=(
    "kick-leg-occluder|$kick|--occluder right-leg:3-5|occluder|$kick_basis"
    "byebye-arm-behind-torso|dataset-1_byebye_tired_001.bvh|--azimuth-deg 90|self|$root/data/basis/bandai.etb"
    "walk-legs-out-of-frame|dataset-1_walk_proud_002.bvh|--distance-m 6 --camera-height-m 1.8 --frame-cut bottom:both-legs:6-9|out-of-frame|$root/data/basis/bandai.etb"
    "walk-occluder-and-frame-cut|dataset-1_walk_proud_001.bvh|--distance-m 6 --camera-height-m 1.8 --occluder both-legs:2-4 --frame-cut bottom:both-legs:7-10|occluder,out-of-frame|$root/data/basis/bandai.etb"
)
configs=(frozen paper default regularised)
config_options() {
    case "$1" in
    frozen) echo "--no-completion" ;;
    paper) echo "--completion paper" ;;
    default) echo "" ;;
    regularised) echo "--completion regularised" ;;
    esac
}

row() { printf '| %s ' "$@"; echo '|'; }
# Runs a command with its output in a log file; on failure shows the log.
logged() {
    local log=$1
    shift
    if ! "$@" >"$log" 2>&1; then
        echo "occlusion-benchmark: failed: $*" >&2
        tail -n 5 "$log" >&2
        exit 1
    fi
}
results="$out/results.md"
{
    echo "# Tracking through occlusion ($(date -u +%Y-%m-%d), $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown))"
    echo
    echo "| sequence | config | hidden MPJPE (mm) | all joints MPJPE (mm) | visible MPJPE (mm) | visible, no occlusion (mm) | reacquired within 30 mm | mean / max time (s) | decision agreement |"
    echo "|---|---|---:|---:|---:|---:|---|---|---:|"
} >"$results"

for scenario in "${scenarios[@]}"; do
    IFS='|' read -r name clip render_options reasons basis <<<"$scenario"
    [ -n "$only" ] && [ "$only" != "$name" ] && continue
    seq="$out/seq/$name"
    clean="$out/seq/$name-clean"
    echo "occlusion-benchmark: $name" >&2
    # shellcheck disable=SC2086
    logged "$out/$name-render.log" \
        "$bin" render --motion "$bandai/$clip" --out "$seq" --width 320 --height 240 --seconds 0 $render_options
    # The same motion through the same camera without the occluders. (A
    # frame cut is the camera's framing, so it stays: for it this reference
    # is the sequence itself.)
    logged "$out/$name-clean-render.log" "$bin" render --motion "$bandai/$clip" --out "$clean" \
        --camera "$seq/camera.json" --seconds 0
    logged "$out/$name-clean-track.log" "$bin" track --sequence "$clean" --basis "$basis" --out "$clean/tracked.bvh" --quiet
    clean_visible=$("$bin" eval --sequence "$clean" --tracked "$clean/tracked.bvh" \
        --occlusion "$seq/occlusion.json" --hidden-why "$reasons" | awk '/^visible/ {print $5}')
    for config in "${configs[@]}"; do
        # shellcheck disable=SC2046
        logged "$out/$name-track-$config.log" "$bin" track --sequence "$seq" --basis "$basis" \
            $(config_options "$config") --out "$seq/tracked-$config.bvh" --log "$seq/track-$config.jsonl" --quiet
        "$bin" eval --sequence "$seq" --tracked "$seq/tracked-$config.bvh" --occlusion "$seq/occlusion.json" \
            --hidden-why "$reasons" --decisions "$seq/track-$config.jsonl" >"$seq/eval-$config.txt"
        e="$seq/eval-$config.txt"
        all=$(awk '/^MPJPE/ {print $3}' "$e")
        hidden=$(awk '/^hidden/ {print $5}' "$e")
        visible=$(awk '/^visible/ {print $5}' "$e")
        reacquired=$(awk '/^reacquired/ {print $2 " of " $4}' "$e")
        times=$(awk '/^reacquired/ {print $10 " / " $13}' "$e")
        agreement=$(awk '/^decisions/ {print $2}' "$e")
        row "$name" "$config" "$hidden" "$all" "$visible" "$clean_visible" "$reacquired" "$times" "$agreement" >>"$results"
    done
done
cat "$results"
