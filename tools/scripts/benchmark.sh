#!/usr/bin/env bash
# The accuracy benchmark (docs/benchmark.md): renders ground-truth sequences
# from CMU and Bandai motion capture, tracks each with the default
# configuration, the default without the texture (drift) term and the
# paper's configuration, scores them with `eigentrack eval` and writes a
# markdown table to out/benchmark/results.md.
#
#   tools/scripts/benchmark.sh [--out DIR] [--no-build] [--no-robustness]
#                              [--only NAME] [--configs LIST] [--runs N]
#                              [--keep-videos]
#
# --runs N tracks every sequence N times (N ≤ 8), at presmoothing σ 0.70
# (the default), 0.69, 0.71, 0.72, 0.68, 0.73, 0.67, 0.74, and reports the
# mean over the runs with their range: the tracker is chaotic, and one run
# cannot tell a 10 % change from chance. --configs picks configurations
# (default, no-limits, no-texture, balance, paper, band-pass, no-reacquire,
# no-fair-check; comma-separated).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="$root/out/benchmark"
build_tracker=1
robustness=1
only=""
keep_videos=0
runs=1
only_configs=""
while [ $# -gt 0 ]; do
    case "$1" in
        --out) out="$2"; shift 2 ;;
        --no-build) build_tracker=0; shift ;;
        --no-robustness) robustness=0; shift ;;
        --only) only="$2"; shift 2 ;;
        --keep-videos) keep_videos=1; shift ;;
        --runs) runs="$2"; shift 2 ;;
        --configs) only_configs="$2"; shift 2 ;;
        -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "benchmark: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done

if ! [[ "$runs" =~ ^[1-8]$ ]]; then echo "benchmark: --runs $runs: give 1 to 8" >&2; exit 2; fi
sigmas=(0.70 0.69 0.71 0.72 0.68 0.73 0.67 0.74)

# The release build: reuse it when it exists (rebuilding only the command,
# so that the numbers are those of the tracker in the work tree), else
# install the packages and build it.
EIGENTRACK_BUILD="${EIGENTRACK_BUILD:-$root/build/release}"
export EIGENTRACK_BUILD
if [ -x "$EIGENTRACK_BUILD/tools/eigentrack" ]; then
    if [ "$build_tracker" = 1 ]; then cmake --build "$EIGENTRACK_BUILD" -j2 --target eigentrack >/dev/null; fi
else
    source "$root/tools/scripts/setup.sh"
fi
bin="$EIGENTRACK_BUILD/tools/eigentrack"

cmu="$root/data/cmu"
shared="${EIGENTRACK_SHARED_DATA:-$root/../shared/data}"
bandai="$shared/mocap/bandai-1"
have_bandai=1
if [ ! -d "$bandai" ]; then
    have_bandai=0
    echo "benchmark: $bandai is absent: the Bandai sequences are SKIPPED" >&2
fi

mkdir -p "$out/seq"
rows_main="$out/rows-main.md"
rows_robust="$out/rows-robustness.md"
: >"$rows_main"
: >"$rows_robust"
failures=0
started=$SECONDS

# Sequences: name | test clip | render options | joint-limit training files
# (never the test clip; see docs/benchmark.md for the split).
b="$bandai/dataset-1"
sequences=("cmu-131_01|$cmu/131_01.bvh|--distance-m 4 --shape $cmu/shape.json|$cmu/131_02.bvh $cmu/131_03.bvh")
if [ "$have_bandai" = 1 ]; then
    sequences+=(
        "bandai-walk|${b}_walk_normal_001.bvh|--distance-m 5 --azimuth-deg 90|${b}_walk_active_001.bvh ${b}_walk_happy_001.bvh ${b}_walk_tired_001.bvh"
        "bandai-bow|${b}_bow_normal_001.bvh|--distance-m 4|${b}_bow_active_001.bvh ${b}_bow_happy_001.bvh ${b}_bow_tired_001.bvh"
        "bandai-bye|${b}_bye_normal_001.bvh|--distance-m 4|${b}_bye_active_001.bvh ${b}_bye_happy_001.bvh ${b}_bye_tired_001.bvh"
        "bandai-kick|${b}_kick_normal_001.bvh|--distance-m 4|${b}_punch_normal_001.bvh ${b}_slash_normal_001.bvh ${b}_slash_normal_002.bvh"
        "bandai-dance|${b}_dance-short_normal_001.bvh|--distance-m 4|${b}_walk_musical_001.bvh ${b}_byebye_musical_001.bvh ${b}_slash_normal_001.bvh"
        "bandai-punch|${b}_punch_normal_002.bvh|--distance-m 4|${b}_punch_normal_001.bvh ${b}_slash_normal_001.bvh ${b}_slash_normal_002.bvh"
    )
fi

# Robustness variants, at 320x240 unless the options say otherwise (a later
# --width/--height wins): name | render options [| sequences, when not
# robust_sequences].
variants=(
    "orientation-light|--lighting orientation"
    "blur-1|--blur 1"
    "noise-5|--noise 5"
    "contrast-0.5|--contrast 0.5"
    "person-90px|--person-height-px 90"
    # At 320x240 a walking person 200 px tall leaves the image; 640x480 keeps them in.
    "person-200px|--person-height-px 200 --camera-height-m 1.0 --width 640 --height 480"
    # A large person at 320x240, framed whole (camera at hip height): the
    # tracker's pixel constants at the big end of the 90-200 px range
    # (docs/tracker.md, "Person size").
    "person-160px|--person-height-px 160 --camera-height-m 0.9|bandai-bye bandai-punch"
    # A light circling the person once every 4 s, and a body with little
    # texture: the brightness terms' two weak spots (docs/tracker.md,
    # "Lighting and texture, measured"), on the slow motions they hurt most.
    "moving-light|--lighting moving|bandai-bye bandai-dance"
    "texture-8|--texture-contrast 8|bandai-bye bandai-dance bandai-kick"
    # A camera's automatic exposure at work: the frame's gain swings by
    # ±20 % every 5 s (docs/tracker.md, "Exposure compensation").
    "exposure-drift|--exposure-drift 0.2"
)
robust_sequences="cmu-131_01 bandai-kick"

# The completion's basis must not have seen the test clips either. CMU: the
# built-in one (131_02 + 131_03). Bandai: the shipped basis' training split
# without the clips above, trained here (the built-in Bandai basis holds them).
heldout_basis="$out/bandai-heldout.etb"
if [ "$have_bandai" = 1 ]; then
    heldout_list="$out/bandai-train-heldout.txt"
    cp "$root/data/split/bandai-train.txt" "$heldout_list"
    for sequence in "${sequences[@]}"; do
        IFS='|' read -r _ motion _ _ <<<"$sequence"
        clip=$(basename "$motion")
        grep -v -x -F "$clip" "$heldout_list" >"$heldout_list.tmp" || true
        mv "$heldout_list.tmp" "$heldout_list"
    done
    "$bin" train --list "$heldout_list" --data "$bandai" --rate 30 --out "$heldout_basis" >"$out/train-heldout.log" 2>&1 ||
        { echo "benchmark: training $heldout_basis failed (see $out/train-heldout.log)" >&2; exit 1; }
fi

# A run that takes longer than this (s) has hung: it is recorded as failed.
track_timeout=600

# no-limits: the default as the interface's bare command runs it, without
# --limits-from (docs/tracker.md, "What the limits are worth"). band-pass: the
# brightness terms on a difference of Gaussians (docs/tracker.md, "Band-pass
# brightness"), off by default. balance: with the balance term
# (docs/tracker.md, "Balance"), off by default. no-reacquire: the default
# without re-acquisition (docs/tracker.md, "Re-acquisition"). no-fair-check:
# the default without re-acquisition's checks at a fair fit (docs/tracker.md,
# "Re-acquisition at a fair fit"). no-root-inertia: the root's rotation with
# the other joints' motion prior (docs/tracker.md, "The root's inertia").
configs=("default|" "no-limits|" "no-texture|--no-texture" "balance|--set balance_weight=4" "paper|--config paper"
    "band-pass|--set band_pass=1" "no-reacquire|--set reacquire_interval=0" "no-fair-check|--set reacquire_period=0"
    "no-root-inertia|--set root_rotation_prior_weight=0.02")
if [ -n "$only_configs" ]; then
    chosen=()
    for entry in "${configs[@]}"; do
        if [[ ",$only_configs," == *",${entry%%|*},"* ]]; then chosen+=("$entry"); fi
    done
    if [ ${#chosen[@]} -eq 0 ]; then echo "benchmark: --configs $only_configs names no configuration" >&2; exit 2; fi
    configs=("${chosen[@]}")
fi

# number: the first match of a sed expression in a file, or "-".
extract() { sed -n "$1" "$2" | head -n 1 | grep . || echo "-"; }

# Renders one sequence folder, tracks it with every configuration and
# appends one table row per configuration to $rows.
run_sequence() {
    local label="$1" motion="$2" render_options="$3" training="$4" dir="$5" rows="$6" variant="$7"
    local limits=() basis=() t
    case "$motion" in "$bandai"/*) basis=(--basis "$heldout_basis") ;; esac
    for t in $training; do
        if [ "$t" = "$motion" ]; then echo "benchmark: $label trains on its own test clip" >&2; exit 1; fi
        limits+=(--limits-from "$t")
    done
    mkdir -p "$dir"
    # shellcheck disable=SC2086  # the options are words
    if ! "$bin" render --motion "$motion" --out "$dir" --seconds 10 --preview "$dir/preview.png" \
        $render_options >"$dir/render.log" 2>&1; then
        echo "benchmark: $label: render FAILED (see $dir/render.log)" >&2
        echo "| $label |${variant:+ $variant |} - | render failed | | | | | |" >>"$rows"
        failures=$((failures + 1))
        return
    fi
    local frames width height resolution
    frames=$(extract 's/^Frames: *\([0-9]*\).*/\1/p' "$dir/truth.bvh")
    width=$(extract 's/.*"width": *\([0-9]*\).*/\1/p' "$dir/camera.json")
    height=$(extract 's/.*"height": *\([0-9]*\).*/\1/p' "$dir/camera.json")
    resolution="${width}x${height}"
    local seconds
    seconds=$(awk -v n="$frames" 'BEGIN { printf "%.1f", n / 30 }')
    local entry name flags
    for entry in "${configs[@]}"; do
        name="${entry%%|*}"
        flags="${entry#*|}"
        local run_limits=("${limits[@]}")
        if [ "$name" = no-limits ]; then run_limits=(); fi
        # Run 1 at the default σ keeps the files of a single run's names.
        local r means=() p95s=() ms="" losses="" failed=0
        for ((r = 1; r <= runs; r++)); do
            local suffix="" sigma_flag=()
            if [ "$r" -gt 1 ]; then suffix="-r$r"; sigma_flag=(--set "presmooth_sigma=${sigmas[r - 1]}"); fi
            local tracked="$dir/tracked-$name$suffix.bvh" summary="$dir/eval-$name$suffix.json"
            local log="$dir/track-$name$suffix.log"
            # shellcheck disable=SC2086
            if ! timeout "$track_timeout" "$bin" track --sequence "$dir" --out "$tracked" --log "$dir/track-$name$suffix.jsonl" \
                --quiet $flags ${sigma_flag[@]+"${sigma_flag[@]}"} ${run_limits[@]+"${run_limits[@]}"} "${basis[@]}" >"$log" 2>&1 ||
                ! "$bin" eval --sequence "$dir" --tracked "$tracked" --json "$summary" >"$dir/eval-$name$suffix.log" 2>&1; then
                echo "benchmark: $label $resolution $name run $r: FAILED (see $dir/*-$name$suffix.log)" >&2
                failed=1
                break
            fi
            local mean p95
            mean=$(extract 's/.*"mpjpe_mm": {"mean": \([^,]*\),.*/\1/p' "$summary")
            p95=$(extract 's/.*"mpjpe_mm": {.*"p95": \([^,]*\),.*/\1/p' "$summary")
            if ! [[ "$mean" =~ ^[0-9.]+$ && "$p95" =~ ^[0-9.]+$ ]]; then
                echo "benchmark: $label $resolution $name run $r: no MPJPE in $summary" >&2
                failed=1
                break
            fi
            means+=("$mean")
            p95s+=("$p95")
            if [ "$r" = 1 ]; then
                ms=$(extract 's/^tracked .* median \([0-9.]*\) ms.*/\1/p' "$log")
                losses=$(extract 's/.*; \([0-9]*\) loss events.*/\1/p' "$log")
            fi
        done
        if [ "$failed" = 1 ]; then
            echo "| $label |${variant:+ $variant |} $resolution | $name | $frames | failed | | | | |" >>"$rows"
            failures=$((failures + 1))
            continue
        fi
        local summary_line
        summary_line=$(for ((r = 0; r < ${#means[@]}; r++)); do echo "${means[r]} ${p95s[r]}"; done |
            awk '{ m += $1; p += $2; if (NR == 1 || $1 < lo) lo = $1; if (NR == 1 || $1 > hi) hi = $1 }
                 END { printf "%.1f %.1f %.0f–%.0f", m / NR, p / NR, lo, hi }')
        local mean_all p95_all range
        read -r mean_all p95_all range <<<"$summary_line"
        if [ "$runs" = 1 ]; then range="1"; else range="$runs: $range"; fi
        printf '| %s |%s %s | %s | %s (%s s) | %s | %s | %s | %s | %s |\n' "$label" "${variant:+ $variant |}" \
            "$resolution" "$name" "$frames" "$seconds" "$mean_all" "$p95_all" "$range" "$ms" "$losses" >>"$rows"
        printf 'benchmark: %-13s %-18s %-8s %-10s MPJPE %7.1f mm (p95 %7.1f; runs %s), %s ms/frame\n' "$label" "$variant" \
            "$resolution" "$name" "$mean_all" "$p95_all" "$range" "$ms" >&2
    done
    if [ "$keep_videos" = 0 ]; then rm -f "$dir/video.y4m"; fi
}

for sequence in "${sequences[@]}"; do
    IFS='|' read -r name motion options training <<<"$sequence"
    if [ -n "$only" ] && [ "$only" != "$name" ]; then continue; fi
    for size in "320 240" "640 480"; do
        read -r w h <<<"$size"
        run_sequence "$name" "$motion" "$options --width $w --height $h" "$training" \
            "$out/seq/$name-${w}x$h" "$rows_main" ""
    done
    if [ "$robustness" = 1 ]; then
        for variant in "${variants[@]}"; do
            IFS='|' read -r vname voptions vsequences <<<"$variant"
            if [[ " ${vsequences:-$robust_sequences} " != *" $name "* ]]; then continue; fi
            run_sequence "$name" "$motion" "$options --width 320 --height 240 $voptions" "$training" \
                "$out/seq/$name-$vname" "$rows_robust" "$vname"
        done
    fi
done

elapsed=$((SECONDS - started))
commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
if [ -n "$(git -C "$root" status --porcelain -- core tools 2>/dev/null)" ]; then commit="$commit + uncommitted changes"; fi
columns='resolution | config | frames | MPJPE mean (mm) | MPJPE p95 (mm) | runs (range of the means, mm) | median ms/frame | loss events |'
rule='| --- | --- | --- | --- | --- | --- | --- | --- |'
{
    echo "# Tracker accuracy benchmark"
    echo
    echo "$(date -u '+%Y-%m-%d %H:%M UTC'), commit $commit, $(nproc) cores, $elapsed s in all."
    echo "Produced by \`tools/scripts/benchmark.sh\`; the method is in docs/benchmark.md."
    echo "Every sequence starts from the true pose of its first frame; 30 fps."
    if [ "$have_bandai" = 0 ]; then
        echo
        echo "**$bandai is absent: the Bandai sequences were skipped.**"
    fi
    echo
    echo "## Sequences"
    echo
    echo "| sequence | $columns"
    echo "$rule --- |"
    cat "$rows_main"
    if [ -s "$rows_robust" ]; then
        echo
        echo "## Robustness (320x240 unless stated)"
        echo
        echo "| sequence | variant | $columns"
        echo "$rule --- | --- |"
        cat "$rows_robust"
    fi
} >"$out/results.md"
rm -f "$rows_main" "$rows_robust"
cat "$out/results.md"
echo "benchmark: $elapsed s; table in $out/results.md; sequences in $out/seq" >&2
if [ "$failures" -gt 0 ]; then
    echo "benchmark: $failures runs FAILED" >&2
    exit 1
fi
