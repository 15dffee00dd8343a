#!/usr/bin/env bash
# The demo on bundled data: renders CMU 131_01 (start-walk-stop, 8.3 s) at
# 320x240 with a striped panel crossing in front of the legs from 3 s to
# 5 s, tracks it from the first frame's true pose with the built-in posture
# eigenbasis completing what the panel hides, and again with hidden joints
# frozen, then prints the errors and writes the overlay and the angle plot.
# Output goes to out/demo/.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
bin="$EIGENTRACK_BUILD/tools/eigentrack"
out="$EIGENTRACK_ROOT/out/demo"
data="$EIGENTRACK_ROOT/data/cmu"
mkdir -p "$out"
seq="$out/sequence"
"$bin" render --motion "$data/131_01.bvh" --shape "$data/shape.json" --out "$seq" --width 320 --height 240 --fps 30 \
    --seconds 10 --occluder both-legs:3-5
common=(--sequence "$seq" --fixed LHipJoint,RHipJoint,LeftCollar,RightCollar,lhand,rhand
        --limits-from "$data/131_02.bvh" --limits-from "$data/131_03.bvh" --quiet)
"$bin" track "${common[@]}" --out "$out/tracked.bvh" --log "$out/track.jsonl"
"$bin" track "${common[@]}" --no-completion --out "$out/frozen.bvh" --log "$out/frozen.jsonl"
"$bin" eval --sequence "$seq" --tracked "$out/tracked.bvh" --csv "$out/errors.csv" --plot "$out/errors.png" >/dev/null
"$bin" overlay --sequence "$seq" --tracked "$out/tracked.bvh" --log "$out/track.jsonl" --out "$out/overlay.y4m" \
    --sheet "$out/sheet.png" --plot "$out/angle.png" --plot-joint LeftHip --plot-axis x

# The errors: every joint over the clip, and the legs while the panel hides
# them (frames 90-150).
legs=LeftHip,LeftKnee,LeftAnkle,RightHip,RightKnee,RightAnkle
# "root-aligned" moves the tracked root onto the true one: the posture's
# error without the root's (mostly depth) error.
scores() {
    "$bin" eval --sequence "$seq" --tracked "$1" "${@:2}" | awk '/^MPJPE/ {m = $3} /^root-aligned/ {r = $3} END {print m, r}'
}
printf '\n%-28s %14s %18s %26s\n' "hidden joints" "MPJPE all (mm)" "legs, 3-5 s (mm)" "legs, 3-5 s, root-aligned"
for run in "completed (built-in basis)|tracked" "frozen at last value|frozen"; do
    IFS='|' read -r label file <<<"$run"
    read -r all _ < <(scores "$out/$file.bvh")
    read -r legs_mm legs_aligned < <(scores "$out/$file.bvh" --joints $legs --frames 90-150)
    printf '%-28s %14s %18s %26s\n' "$label" "$all" "$legs_mm" "$legs_aligned"
done
echo "demo: results in $out (tracked.bvh, overlay.y4m, sheet.png, angle.png, errors.png, errors.csv, track.jsonl)"
