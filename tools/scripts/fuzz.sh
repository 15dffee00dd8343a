#!/usr/bin/env bash
# The libFuzzer targets of tests/fuzz (docs/inputs.md): installs clang and
# its runtimes when missing, builds the "fuzz" preset (clang, ASan + UBSan)
# in $EIGENTRACK_FUZZ_BUILD (default build/fuzz) and runs the targets one
# at a time, each as one process (no -jobs/-workers: the machine is shared).
#
#   fuzz.sh ci                     every target for $EIGENTRACK_FUZZ_CI_SECONDS
#                                  (default 15) from its seed corpus, as a
#                                  regression check; fails on any finding.
#                                  Budget: at most 5 minutes including the
#                                  build on an idle 2-core machine (build
#                                  about 1 CPU-minute, then 8 targets × 16 s).
#   fuzz.sh long SECONDS [TARGET…] every target (or those named) for SECONDS,
#                                  keeping what it learns in the build tree's
#                                  corpus; prints executions and coverage.
#
# A finding (crash, hang, leak, undefined behaviour, out of memory) stops the
# run; its input is in $EIGENTRACK_FUZZ_BUILD/fuzz-out/<target>/ and is
# replayed with `<build>/tests/fuzz/<target>_fuzz <input>`. Each one becomes a
# unit test (tests/fuzz_regression_test.cpp).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${EIGENTRACK_FUZZ_BUILD:-$root/build/fuzz}"
targets_all=(bvh y4m json camera shape basis config vmc)

usage()
{
    echo "usage: fuzz.sh ci | fuzz.sh long SECONDS [TARGET...]   (targets: ${targets_all[*]})" >&2
    exit 2
}

mode="${1:-}"
case "$mode" in
ci) seconds="${EIGENTRACK_FUZZ_CI_SECONDS:-15}"; shift; targets=("${targets_all[@]}") ;;
long)
    [ $# -ge 2 ] || usage
    seconds="$2"; shift 2
    if [ $# -gt 0 ]; then targets=("$@"); else targets=("${targets_all[@]}"); fi
    ;;
*) usage ;;
esac

# clang-14 and libclang-rt-14-dev (libFuzzer, ASan, UBSan runtimes) are
# Debian 12's; GoogleTest because tests/CMakeLists.txt looks for it.
packages=(clang-14 libclang-rt-14-dev cmake make libeigen3-dev libgtest-dev)
source "$root/tools/scripts/lib/packages.sh"
require_packages fuzz "${packages[@]}"

cmake -S "$root" --preset fuzz -B "$build" >/dev/null
cmake --build "$build" -j2 --target fuzz_targets

dictionary()
{
    case "$1" in
    bvh | vmc) echo "$root/tests/fuzz/bvh.dict" ;;
    y4m) echo "$root/tests/fuzz/y4m.dict" ;;
    basis) echo "$root/tests/fuzz/basis.dict" ;;
    *) echo "$root/tests/fuzz/json.dict" ;;
    esac
}

failed=0
printf '%-8s %10s %8s %8s %6s %s\n' target runs exec/s cov ft result
for target in "${targets[@]}"; do
    binary="$build/tests/fuzz/${target}_fuzz"
    [ -x "$binary" ] || { echo "fuzz: no target '$target'" >&2; exit 2; }
    out="$build/fuzz-out/$target"
    mkdir -p "$out"
    if [ "$mode" = ci ]; then
        # A fresh corpus and a fixed seed: the same check every time.
        corpus="$(mktemp -d)"
        seed=(-seed=1)
    else
        corpus="$build/fuzz-corpus/$target"
        mkdir -p "$corpus"
        seed=()
    fi
    log="$out/$target.log"
    status=0
    ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
        "$binary" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 "${seed[@]}" -dict="$(dictionary "$target")" -artifact_prefix="$out/" \
        "$corpus" "$root/tests/fuzz/corpus/$target" >"$log" 2>&1 || status=$?
    [ "$mode" = ci ] && rm -rf "$corpus"
    last="$(grep -E '^#[0-9]+' "$log" | tail -1 || true)"
    runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
    rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)"
    cov="$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")"
    ft="$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")"
    if [ "$status" -eq 0 ]; then
        result=ok
    else
        result="FINDING (exit $status), log $log"
        failed=1
    fi
    printf '%-8s %10s %8s %8s %6s %s\n' "$target" "${runs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$result"
    if [ "$status" -ne 0 ]; then
        grep -E 'ERROR|FUZZ_CHECK|runtime error|SUMMARY|Test unit written' "$log" | head -20 >&2 || true
    fi
done
exit "$failed"
