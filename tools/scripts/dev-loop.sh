#!/usr/bin/env bash
# The tracker's development loop (docs/tracker.md): seven short renders of
# the accuracy benchmark's motions, rendered once and cached, tracked with
# `--no-completion` (the posture prior from a basis that has not seen the
# clips, but no completion) and joint limits from three clips of the same
# kind of motion, scored with `eigentrack eval`; one line per sequence.
#
#   tools/scripts/dev-loop.sh TAG SEQ[,SEQ...] [WxH] [track options...]
#   tools/scripts/dev-loop.sh --summary TAG...
#
# SEQ: cmu walk bow bye kick dance punch. TAG names the run's files
# (tracked-TAG.bvh, eval-TAG.json) in out/dev-loop/seq/SEQ-WxH; --summary
# prints the mean / p95 of each sequence for the given tags. The walks and
# the kick are chaotic (a small change early decides which limb is lost):
# compare means over runs with --set presmooth_sigma=0.69, 0.70, 0.71, 0.72.
# Environment: EIGENTRACK_BUILD (default build/release) holds
# tools/eigentrack; DEV replaces --no-completion; LIMITS_BANDAI (a file or
# folder) replaces the Bandai sequences' joint-limit clips, NOLIMITS=1
# drops the limits; RENDER_EXTRA adds render options (those renders are
# cached in SEQ-WxH-<hash of the options>); DEV_LOOP_OUT replaces out/dev-loop.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="${DEV_LOOP_OUT:-$root/out/dev-loop}"
bin="${EIGENTRACK_BUILD:-$root/build/release}/tools/eigentrack"
sequences="cmu walk kick punch bow bye dance"

if [ "${1:-}" = "--summary" ]; then
    shift
    size="${SIZE:-320x240}"
    for tag in "$@"; do
        printf '%-10s' "$tag"
        for s in $sequences; do
            f="$out/seq/$s-$size${RENDER_EXTRA:+-$(printf '%s' "$RENDER_EXTRA" | md5sum | cut -c1-8)}/eval-$tag.json"
            [ -f "$f" ] || continue
            read -r mean p95 < <(sed -n 's/.*"mpjpe_mm": {"mean": \([^,]*\),.*"p95": \([^,]*\),.*/\1 \2/p' "$f")
            printf ' %s %5.0f/%-5.0f' "$s" "$mean" "$p95"
        done
        echo
    done
    exit 0
fi
usage() { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; }
if [ "${1:-}" = "-h" ] || [ "${1:-}" = "--help" ]; then usage; exit 0; fi
if [ $# -lt 2 ]; then usage >&2; exit 2; fi
if [ ! -x "$bin" ]; then
    echo "dev-loop: $bin is missing: build the tools first (cmake --build <build> --target eigentrack)" >&2
    exit 1
fi

# The posture prior's basis must not have seen the test clips: the Bandai
# training split without the six clips below (as benchmark.sh does), trained
# once. CMU's built-in basis (131_02 + 131_03) has not seen 131_01.
bandai_data="$root/../shared/data/mocap/bandai-1"
heldout="$out/bandai-heldout.etb"
# Loops started side by side after a rebuild would all train it at once and
# read each other's half-written file: the first trains under the lock, the
# others find it done. The basis is written to a temporary name and renamed.
mkdir -p "$out"
if ! (
    flock 9
    if [ ! -f "$heldout" ] || [ "$bin" -nt "$heldout" ]; then
        grep -v -x -F -e dataset-1_walk_normal_001.bvh -e dataset-1_bow_normal_001.bvh -e dataset-1_bye_normal_001.bvh \
            -e dataset-1_kick_normal_001.bvh -e dataset-1_dance-short_normal_001.bvh -e dataset-1_punch_normal_002.bvh \
            "$root/data/split/bandai-train.txt" >"$out/bandai-train-heldout.txt"
        "$bin" train --list "$out/bandai-train-heldout.txt" --data "$bandai_data" --rate 30 --out "$heldout.part" \
            >"$out/train-heldout.log" 2>&1 && mv "$heldout.part" "$heldout"
    fi
) 9>"$out/.heldout.lock"; then
    echo "dev-loop: training $heldout failed (see $out/train-heldout.log)" >&2
    exit 1
fi

tag="$1"; seqs="$2"; shift 2
size=320x240
if [ $# -gt 0 ] && [[ "$1" =~ ^[0-9]+x[0-9]+$ ]]; then size="$1"; shift; fi
w="${size%x*}"; h="${size#*x}"
cmu="$root/data/cmu"
b="$root/../shared/data/mocap/bandai-1/dataset-1"
for s in ${seqs//,/ }; do
    case "$s" in
        cmu) m=$cmu/131_01.bvh; o="--distance-m 4 --shape $cmu/shape.json"; t="$cmu/131_02.bvh $cmu/131_03.bvh" ;;
        walk) m=${b}_walk_normal_001.bvh; o="--distance-m 5 --azimuth-deg 90"
              t="${b}_walk_active_001.bvh ${b}_walk_happy_001.bvh ${b}_walk_tired_001.bvh" ;;
        bow) m=${b}_bow_normal_001.bvh; o="--distance-m 4"; t="${b}_bow_active_001.bvh ${b}_bow_happy_001.bvh ${b}_bow_tired_001.bvh" ;;
        bye) m=${b}_bye_normal_001.bvh; o="--distance-m 4"; t="${b}_bye_active_001.bvh ${b}_bye_happy_001.bvh ${b}_bye_tired_001.bvh" ;;
        kick) m=${b}_kick_normal_001.bvh; o="--distance-m 4"
              t="${b}_punch_normal_001.bvh ${b}_slash_normal_001.bvh ${b}_slash_normal_002.bvh" ;;
        dance) m=${b}_dance-short_normal_001.bvh; o="--distance-m 4"
               t="${b}_walk_musical_001.bvh ${b}_byebye_musical_001.bvh ${b}_slash_normal_001.bvh" ;;
        punch) m=${b}_punch_normal_002.bvh; o="--distance-m 4"
               t="${b}_punch_normal_001.bvh ${b}_slash_normal_001.bvh ${b}_slash_normal_002.bvh" ;;
        *) echo "dev-loop: unknown sequence '$s' (one of: $sequences)" >&2; exit 2 ;;
    esac
    # Renders with extra options are cached apart, under a hash of them.
    d="$out/seq/$s-$size${RENDER_EXTRA:+-$(printf '%s' "$RENDER_EXTRA" | md5sum | cut -c1-8)}"
    # Loops started side by side (one per presmoothing σ) share the cache:
    # the first renders under the lock, the others wait for its video
    # instead of tracking a half-written one.
    mkdir -p "$d"
    if ! (
        flock 9
        if [ ! -f "$d/video.y4m" ]; then
            # shellcheck disable=SC2086 # option lists
            "$bin" render --motion "$m" --out "$d" --seconds 10 $o ${RENDER_EXTRA:-} --width "$w" --height "$h" \
                >"$d/render.log" 2>&1 || { rm -f "$d/video.y4m"; exit 1; }
        fi
    ) 9>"$d/.render.lock"; then
        echo "dev-loop: render of $s failed (see $d/render.log)" >&2
        continue
    fi
    limits=()
    for x in $t; do limits+=(--limits-from "$x"); done
    basis=()
    if [ "$s" != cmu ]; then basis=(--basis "$heldout"); fi
    if [ -n "${LIMITS_BANDAI:-}" ] && [ "$s" != cmu ]; then limits=(--limits-from "$LIMITS_BANDAI"); fi
    if [ -n "${NOLIMITS:-}" ]; then limits=(); fi
    # shellcheck disable=SC2086 # DEV is an option list
    if ! "$bin" track --sequence "$d" --out "$d/tracked-$tag.bvh" --log "$d/track-$tag.jsonl" --quiet \
        ${limits[@]+"${limits[@]}"} ${basis[@]+"${basis[@]}"} ${DEV:---no-completion} "$@" >"$d/track-$tag.log" 2>&1; then
        echo "dev-loop: tracking $s failed (see $d/track-$tag.log)" >&2; continue
    fi
    "$bin" eval --sequence "$d" --tracked "$d/tracked-$tag.bvh" --json "$d/eval-$tag.json" --csv "$d/eval-$tag.csv" \
        >"$d/eval-$tag.log" 2>&1 || { echo "dev-loop: eval of $s failed (see $d/eval-$tag.log)" >&2; continue; }
    mean=$(sed -n 's/.*"mpjpe_mm": {"mean": \([^,]*\),.*/\1/p' "$d/eval-$tag.json")
    p95=$(sed -n 's/.*"mpjpe_mm": {.*"p95": \([^,]*\),.*/\1/p' "$d/eval-$tag.json")
    ms=$(sed -n 's/^tracked .* median \([0-9.]*\) ms.*/\1/p' "$d/track-$tag.log")
    printf '%-10s %-6s %-8s mean %7.1f p95 %7.1f  %s ms/frame\n' "$tag" "$s" "$size" "$mean" "$p95" "${ms:-?}"
done
