#!/usr/bin/env bash
# Tracking through occlusion, measured (docs/occlusion-benchmark.md): four
# rendered 320x240 sequences of held-out Bandai motion, each with one kind of
# occlusion, tracked with the hidden joints frozen, with the paper's
# completion, with the default and with the per-frame regularised
# completion, and scored against occlusion.json.
#
#   tools/scripts/occlusion-benchmark.sh [--out DIR] [--only NAME] [--no-build] [--runs N] [--set KEY=VALUE ...]
#
# --set passes a tracker setting (eigentrack track --set) to every track,
# the clean references' included, to measure a change of the tracker.
# --runs N (1-8) tracks everything N times, at presmoothing σ 0.70 (the
# default), 0.69, 0.71, 0.72, 0.68, 0.73, 0.67, 0.74, and reports the means
# with the range of the hidden MPJPE: one run of this chaotic tracker moves
# by a third either way (docs/occlusion-benchmark.md).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
out="$root/out/occlusion-benchmark"
only=""
build_first=1
runs=1
extra=()
while [ $# -gt 0 ]; do
    case "$1" in
    --out) out=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --no-build) build_first=0; shift ;;
    --runs) runs=$2; shift 2 ;;
    --set) extra+=(--set "$2"); shift 2 ;;
    *) echo "occlusion-benchmark: unknown option $1" >&2; exit 2 ;;
    esac
done
if ! [[ "$runs" =~ ^[1-8]$ ]]; then echo "occlusion-benchmark: --runs $runs: give 1 to 8" >&2; exit 2; fi
sigmas=(0.70 0.69 0.71 0.72 0.68 0.73 0.67 0.74)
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
    echo "| sequence | config | hidden MPJPE (mm) | hidden, root-aligned (mm) | all joints MPJPE (mm) | visible MPJPE (mm) | visible, no occlusion (mm) | hidden, no occlusion (mm) | reacquired within 30 mm | mean / max time (s) | decision agreement |"
    echo "|---|---|---:|---:|---:|---:|---:|---:|---|---|---:|"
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
    # Per run, one line per configuration: hidden all visible agreement root-aligned-hidden.
    declare -A got=()
    clean_sum=0
    clean_hidden_sum=0
    for ((r = 1; r <= runs; r++)); do
        sigma=()
        suffix=""
        if [ "$r" -gt 1 ]; then sigma=(--set "presmooth_sigma=${sigmas[r - 1]}"); suffix="-r$r"; fi
        logged "$out/$name-clean-track$suffix.log" "$bin" track --sequence "$clean" --basis "$basis" \
            --out "$clean/tracked$suffix.bvh" --quiet ${sigma[@]+"${sigma[@]}"} ${extra[@]+"${extra[@]}"}
        # The clean track scored on the occluded sequence's joint-frames: its
        # "hidden" is the error of the very joints the occluded sequence
        # hides, tracked while they show, the floor a completion works from.
        read -r clean_visible clean_hidden < <("$bin" eval --sequence "$clean" --tracked "$clean/tracked$suffix.bvh" \
            --occlusion "$seq/occlusion.json" --hidden-why "$reasons" | awk '/^hidden/ {h = $5} /^visible/ {v = $5}
                                                                         END {print v, h}')
        clean_sum=$(awk -v a="$clean_sum" -v b="$clean_visible" 'BEGIN { print a + b }')
        clean_hidden_sum=$(awk -v a="$clean_hidden_sum" -v b="$clean_hidden" 'BEGIN { print a + b }')
        for config in "${configs[@]}"; do
            # shellcheck disable=SC2046
            logged "$out/$name-track-$config$suffix.log" "$bin" track --sequence "$seq" --basis "$basis" \
                $(config_options "$config") ${sigma[@]+"${sigma[@]}"} ${extra[@]+"${extra[@]}"} --out "$seq/tracked-$config$suffix.bvh" \
                --log "$seq/track-$config$suffix.jsonl" --quiet
            e="$seq/eval-$config$suffix.txt"
            "$bin" eval --sequence "$seq" --tracked "$seq/tracked-$config$suffix.bvh" --occlusion "$seq/occlusion.json" \
                --hidden-why "$reasons" --decisions "$seq/track-$config$suffix.jsonl" >"$e"
            got[$config]+="$(awk '/^hidden/ {h = $5; r = $8} /^MPJPE/ {a = $3} /^visible/ {v = $5} /^decisions/ {d = $2}
                                 END { sub("%", "", d); print h, a, v, d, r }' "$e")"$'\n'
            if [ "$r" = 1 ]; then
                got[$config-reacquired]=$(awk '/^reacquired/ {print $2 " of " $4}' "$e")
                got[$config-times]=$(awk '/^reacquired/ {print $10 " / " $13}' "$e")
            fi
        done
    done
    clean_visible=$(awk -v a="$clean_sum" -v n="$runs" 'BEGIN { printf "%.2f", a / n }')
    clean_hidden=$(awk -v a="$clean_hidden_sum" -v n="$runs" 'BEGIN { printf "%.2f", a / n }')
    for config in "${configs[@]}"; do
        read -r hidden all visible agreement aligned range < <(printf '%s' "${got[$config]}" | awk '
            NF { h += $1; a += $2; v += $3; d += $4; r += $5; n++
                 if (n == 1 || $1 < lo) lo = $1; if (n == 1 || $1 > hi) hi = $1 }
            END { printf "%.2f %.2f %.2f %.1f%% %.2f %.0f–%.0f\n", h / n, a / n, v / n, d / n, r / n, lo, hi }')
        if [ "$runs" -gt 1 ]; then hidden="$hidden ($runs: $range)"; fi
        row "$name" "$config" "$hidden" "$aligned" "$all" "$visible" "$clean_visible" "$clean_hidden" "${got[$config-reacquired]}" \
            "${got[$config-times]}" "$agreement" >>"$results"
    done
    unset got
done
cat "$results"
