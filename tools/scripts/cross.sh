#!/usr/bin/env bash
# Cross builds for ARM Linux boards, run under qemu-user (docs/cross.md).
#
#   tools/scripts/cross.sh build ARCH      configure and build build/ARCH (aarch64 | armhf)
#   tools/scripts/cross.sh ctest ARCH      build, then run the whole ctest suite as ARM code
#   tools/scripts/cross.sh compare ARCH    track a rendered clip with the host build and the
#                                          ARCH build; fail if the BVHs differ beyond the tolerance
#   tools/scripts/cross.sh test            what CI runs: aarch64 build, ctest and compare;
#                                          armhf build (without the tests) and compare
#   tools/scripts/cross.sh size [ARCH]     stripped sizes, static RAM, tracker state (default aarch64)
#   tools/scripts/cross.sh callgrind       instructions per tracked frame at 320x240 and the
#                                          frame-rate estimate for a Cortex-A72
#
# The host build (for compare and callgrind) is $EIGENTRACK_BUILD, default
# build/release, the tree tools/scripts/test.sh builds. Output goes to out/cross/.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
scripts="$root/tools/scripts"
host_build="${EIGENTRACK_BUILD:-$root/build/release}"
out="$root/out/cross"

usage() { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; }

triplet_of() {
    case "$1" in
        aarch64) echo aarch64-linux-gnu ;;
        armhf) echo arm-linux-gnueabihf ;;
        *) echo "cross: unknown architecture '$1' (aarch64 | armhf)" >&2; exit 2 ;;
    esac
}
qemu_of() {
    case "$1" in
        aarch64) echo qemu-aarch64 ;;
        armhf) echo qemu-arm ;;
    esac
}

# Runs a target program under qemu-user, as ctest does.
run_target() {
    local arch="$1"
    shift
    "$(qemu_of "$arch")" -L "/usr/$(triplet_of "$arch")" "$@"
}

# build ARCH [CMAKE_ARGS...]: configures with the preset (and the arguments,
# which stay in the tree's cache) and builds everything.
build() {
    local arch="$1"
    shift
    triplet_of "$arch" >/dev/null
    source "$scripts/setup-cross.sh"
    cd "$root"
    cmake --preset "$arch" "$@" >/dev/null
    cmake --build --preset "$arch"
}

run_ctest() {
    local arch="$1"
    cd "$root"
    ctest --preset "$arch"
}

# The host program, built if this tree has not been built yet.
host_eigentrack() {
    if [ ! -x "$host_build/tools/eigentrack" ]; then
        cmake -S "$root" -B "$host_build" -DCMAKE_BUILD_TYPE=Release >/dev/null
        cmake --build "$host_build" -j2 --target eigentrack >&2
    fi
    echo "$host_build/tools/eigentrack"
}

# Frame-by-frame difference of two BVH files with the same hierarchy. Writes
# one line per frame (the largest rotation-channel difference, degrees
# modulo 360, and position-channel difference, skeleton units, with their
# channels) to $3, and prints "frames worst_deg worst_units". Fails when the
# hierarchies or the frame counts differ.
bvh_difference() {
    awk -v table="$3" '
        FNR == 1 { file++; motion = 0; frame = 0 }
        !motion && file == 1 { header1[++lines1] = $0 }
        !motion && file == 2 { header2[++lines2] = $0 }
        !motion && file == 1 && ($1 == "ROOT" || $1 == "JOINT") { joint = $2 }
        !motion && file == 1 && $1 == "CHANNELS" {
            for (i = 3; i <= NF; i++) { position[++channels] = ($i ~ /position$/); name[channels] = joint "." $i }
        }
        /^Frame Time:/ { motion = 1; next }
        motion && NF > 0 && file == 1 { for (i = 1; i <= NF; i++) value[frame, i] = $i; frames1 = ++frame; next }
        motion && NF > 0 {
            if (NF != channels) { printf "frame %d has %d values, expected %d\n", frame, NF, channels; bad = 1; exit }
            r = 0; p = 0; rn = "-"; pn = "-"
            for (i = 1; i <= NF; i++) {
                d = $i - value[frame, i]
                if (d < 0) d = -d
                if (position[i]) { if (d > p) { p = d; pn = name[i] } continue }
                d = d % 360
                if (d > 180) d = 360 - d
                if (d > r) { r = d; rn = name[i] }
            }
            printf "frame %d: rotation %.3g deg (%s), position %.3g units (%s)\n", frame, r, rn, p, pn > table
            if (r > worstR) worstR = r
            if (p > worstP) worstP = p
            frames2 = ++frame
        }
        END {
            if (bad) exit 1
            if (lines1 != lines2) { print "the hierarchies differ in length"; exit 1 }
            for (i = 1; i <= lines1; i++) if (header1[i] != header2[i]) { printf "hierarchy line %d differs\n", i; exit 1 }
            if (frames1 != frames2 || frames1 == 0) { printf "frame counts differ: %d and %d\n", frames1, frames2; exit 1 }
            printf "%d %.9g %.9g\n", frames1, worstR, worstP
        }' "$1" "$2"
}

# The largest joint position (mm) and rotation (degrees, the geodesic angle)
# difference over all joints and frames of `eigentrack eval --csv`.
eval_worst() {
    awk -F, '
        NR == 1 {
            for (i = 1; i <= NF; i++) {
                if ($i ~ /_mm$/ && $i != "mpjpe_mm") mm[i] = 1
                if ($i ~ /_deg$/ && $i !~ /local/ && $i != "angle_deg") deg[i] = 1
            }
            next
        }
        { for (i in mm) if ($i > m) m = $i; for (i in deg) if ($i > d) d = $i }
        END { printf "%.9g %.9g\n", m, d }' "$1"
}

# Tolerances of compare, and why. The builds differ by rounding from the
# first frame on: GCC contracts a*b+c into fused multiply-adds on ARM and not
# on the x86-64 baseline, Eigen's packets are NEON rather than SSE2 (scalar
# for doubles on armhf) and libm differs in the last bit. Measured on this
# clip: about 1e-3 degree, then one step to 0.09 degree at frame 88 when a
# rounding-level difference changes a discrete choice (a feature point taken
# or not). The tolerance, 0.25 degree for any rotation channel and 1 mm for
# any joint position, is ten times below the tracker's own frame-to-frame
# jitter under sensor noise (1-3 degrees, docs/tracker.md) and fifteen below
# its error on this clip (15 mm MPJPE), so the board gives the host's answers
# for every practical purpose; a real fault (a wrong code path, an ABI or
# alignment bug) moves joints by degrees and fails.
#
# The clip: Bandai "bye" (waving), which the tracker follows well. On clips
# where it is losing a limb (the CMU walk after 2 s) it is chaotic: the host
# build itself, recompiled with -mfma, differs from the plain host build by
# tens of degrees after a few dozen frames, and so do the ARM builds. Such a
# clip tests the tracker's conditioning, not the port (docs/cross.md).
compare_tolerance_deg=0.25
compare_tolerance_mm=1.0

compare() {
    local arch="$1"
    local target="$root/build/$arch/tools/eigentrack"
    if [ ! -x "$target" ]; then build "$arch"; fi
    local host
    host="$(host_eigentrack)"
    local dir="$out/compare"
    local sequence="$dir/bye-320x240"
    mkdir -p "$dir"
    # Rendered and tracked on the host once, and again when the host program changes.
    if [ ! -f "$sequence/truth.bvh" ] || [ "$host" -nt "$sequence/truth.bvh" ]; then
        "$host" render --motion "$root/data/bandai/dataset-1_bye_normal_001.bvh" --out "$sequence" \
            --width 320 --height 240 --fps 30 --seconds 3 >/dev/null
    fi
    local tracked_host="$dir/tracked-host.bvh" tracked_target="$dir/tracked-$arch.bvh"
    if [ ! -f "$tracked_host" ] || [ "$sequence/truth.bvh" -nt "$tracked_host" ]; then
        "$host" track --sequence "$sequence" --quiet --out "$tracked_host" >/dev/null
    fi
    local started=$SECONDS
    run_target "$arch" "$target" track --sequence "$sequence" --quiet --out "$tracked_target" >/dev/null
    local seconds=$((SECONDS - started))
    local table="$dir/difference-$arch.txt" frames worst_deg worst_units worst_mm worst_joint_deg summary
    summary="$(bvh_difference "$tracked_host" "$tracked_target" "$table")" || {
        echo "cross compare $arch: FAILED: $summary" >&2
        return 1
    }
    read -r frames worst_deg worst_units <<<"$summary"
    "$host" eval --truth "$tracked_host" --tracked "$tracked_target" --shape "$sequence/shape.json" \
        --csv "$dir/eval-$arch.csv" >/dev/null
    read -r worst_mm worst_joint_deg < <(eval_worst "$dir/eval-$arch.csv")
    printf 'cross compare %s: %d frames tracked by the host and by %s under qemu (%d s): largest difference %.3g deg in a rotation channel, %.3g units in a position channel, %.3g mm in a joint position (%.3g deg joint rotation)\n' \
        "$arch" "$frames" "$arch" "$seconds" "$worst_deg" "$worst_units" "$worst_mm" "$worst_joint_deg"
    if awk -v d="$worst_deg" -v m="$worst_mm" -v td="$compare_tolerance_deg" -v tm="$compare_tolerance_mm" \
        'BEGIN { exit !(d <= td && m <= tm) }'; then
        echo "cross compare $arch: within the tolerance ($compare_tolerance_deg deg, $compare_tolerance_mm mm)"
    else
        echo "cross compare $arch: FAILED: beyond the tolerance ($compare_tolerance_deg deg, $compare_tolerance_mm mm); per-frame differences in $table" >&2
        return 1
    fi
}

# CI: every step timed; the timings go to out/cross/test-times.txt.
test_all() {
    mkdir -p "$out"
    local times="$out/test-times.txt" t0 started=$SECONDS
    : >"$times"
    step() {
        local name="$1"
        shift
        t0=$SECONDS
        "$@"
        echo "$name: $((SECONDS - t0)) s" | tee -a "$times" >&2
    }
    step "setup-cross" source "$scripts/setup-cross.sh"
    # aarch64, the main target: everything, the whole suite under qemu.
    step "build aarch64" build aarch64 -DEIGENTRACK_BUILD_TESTS=ON
    step "ctest aarch64" run_ctest aarch64
    step "compare aarch64" compare aarch64
    # armhf: the libraries and programs, and the tracker against the host.
    # Its whole suite would double the time (see docs/cross.md for the
    # measured times); `cross.sh ctest armhf` runs it.
    step "build armhf (no tests)" build armhf -DEIGENTRACK_BUILD_TESTS=OFF
    step "compare armhf" compare armhf
    echo "cross test: $((SECONDS - started)) s in all" | tee -a "$times" >&2
}

command="${1:-}"
case "$command" in
    build | ctest | compare)
        [ $# -eq 2 ] || { usage >&2; exit 2; }
        case "$command" in
            build) build "$2" ;;
            ctest) build "$2" -DEIGENTRACK_BUILD_TESTS=ON; run_ctest "$2" ;;
            compare) compare "$2" ;;
        esac
        ;;
    test) test_all ;;
    size) shift; bash "$scripts/size-report.sh" "$@" ;;
    callgrind) shift; bash "$scripts/callgrind.sh" "$@" ;;
    -h | --help | help) usage ;;
    *) usage >&2; exit 2 ;;
esac
