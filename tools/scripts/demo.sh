#!/usr/bin/env bash
# The demo on bundled data: renders CMU 131_01 (start-walk-stop, 8.3 s) at
# 320x240, tracks it from the first frame's true pose, and prints the
# accuracy. Output goes to out/demo/.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
bin="$EIGENTRACK_BUILD/tools/eigentrack"
out="$EIGENTRACK_ROOT/out/demo"
data="$EIGENTRACK_ROOT/data/cmu"
mkdir -p "$out"
"$bin" render --motion "$data/131_01.bvh" --shape "$data/shape.json" --out "$out/sequence" --width 320 --height 240 --fps 30 --seconds 10
"$bin" track --sequence "$out/sequence" --out "$out/tracked.bvh" --log "$out/track.jsonl" --fixed LHipJoint,RHipJoint \
    --limits-from "$data/131_02.bvh" --limits-from "$data/131_03.bvh"
"$bin" eval --sequence "$out/sequence" --tracked "$out/tracked.bvh" --csv "$out/errors.csv" --plot "$out/errors.png"
echo "demo: results in $out (errors.png, errors.csv, tracked.bvh, track.jsonl)"
