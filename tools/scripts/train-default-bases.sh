#!/usr/bin/env bash
# Trains the default posture bases shipped in data/basis/ (docs/training.md):
#   data/basis/cmu.etb and cmu_basis.hpp   CMU 131_02 + 131_03 (data/split/cmu-train.txt), 30 frames/s
#   data/basis/bandai.etb and bandai_basis.hpp  Bandai dataset 1 training split (data/split/bandai-train.txt), 30 frames/s
# (`eigentrack inspect FILE.etb --header H --symbol S` exports a shipped file again without retraining.)
# The Bandai basis needs ../shared/data/mocap/bandai-1; without it that one is skipped (and said so).
# Uses $EIGENTRACK_BUILD (default build/release), which must hold a built tools/eigentrack.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
build=${EIGENTRACK_BUILD:-build/release}
eigentrack=$build/tools/eigentrack
if [ ! -x "$eigentrack" ]; then
    echo "train-default-bases: $eigentrack is missing: build the tools first (cmake --build $build --target eigentrack)" >&2
    exit 1
fi
# The date in the provenance: that of the last commit to the splits, so that
# retraining the same data gives the same files (else: now).
if [ -z "${SOURCE_DATE_EPOCH:-}" ] && git -C "$root" rev-parse >/dev/null 2>&1; then
    epoch=$(git -C "$root" log -1 --format=%ct -- data/split 2>/dev/null || true)
    [ -n "$epoch" ] && export SOURCE_DATE_EPOCH=$epoch
fi

# CMU 131 never moves these joints (train warns about them); leave them out.
cmu_still=LHipJoint,RHipJoint,LeftCollar,RightCollar,lhand,rhand
"$eigentrack" train --list data/split/cmu-train.txt --data data/cmu --rate 30 --fixed "$cmu_still" \
    --out data/basis/cmu.etb --header data/basis/cmu_basis.hpp --symbol kCmuBasis

bandai=../shared/data/mocap/bandai-1
if [ -d "$bandai" ]; then
    "$eigentrack" train --list data/split/bandai-train.txt --data "$bandai" --rate 30 --out data/basis/bandai.etb \
        --header data/basis/bandai_basis.hpp --symbol kBandaiBasis
else
    echo "train-default-bases: $bandai is absent: data/basis/bandai.etb not retrained" >&2
fi
