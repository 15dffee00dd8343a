#!/usr/bin/env bash
# Static analysis of the device code (core/, hal/, firmware/): clang-tidy with
# the checks in .clang-tidy and cppcheck with tools/static-analysis/. Fails
# on any finding (docs/static-analysis.md).
#
#   tools/scripts/static-analysis.sh [all | clang-tidy | cppcheck]   (default all)
#
# The compilation database comes from a configure-only tree,
# $EIGENTRACK_STATIC_BUILD (default build/static-analysis): nothing is
# compiled. The reports go there too (clang-tidy.txt, cppcheck.txt).
# EIGENTRACK_STATIC_JOBS (default 2) clang-tidy processes run at once.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${EIGENTRACK_STATIC_BUILD:-$root/build/static-analysis}"
jobs="${EIGENTRACK_STATIC_JOBS:-2}"
what="${1:-all}"
case "$what" in
    all | clang-tidy | cppcheck) ;;
    *) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac

# Files whose findings do not fail the run (analysed and reported all the
# same). Empty: every file of core/, hal/ and firmware/ is held to the checks.
excluded=()

packages=(clang-tidy cppcheck cmake g++ libeigen3-dev libgtest-dev)
source "$root/tools/scripts/lib/packages.sh"
require_packages static-analysis "${packages[@]}"

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DEIGENTRACK_BUILD_BENCHMARKS=OFF \
      -DEIGENTRACK_EIGEN_NOMALLOC_TEST=OFF >/dev/null

# The device code's translation units, as the build compiles them.
mapfile -t sources < <(python3 - "$build/compile_commands.json" "$root" <<'EOF'
import json, os, sys
root = sys.argv[2]
seen = set()
for entry in json.load(open(sys.argv[1])):
    path = os.path.relpath(os.path.join(entry["directory"], entry["file"]), root)
    if path.split("/")[0] in ("core", "hal", "firmware") and path not in seen:
        seen.add(path)
        print(path)
EOF
)
if [ ${#sources[@]} -eq 0 ]; then
    echo "static-analysis: no core/, hal/ or firmware/ sources in $build/compile_commands.json" >&2
    exit 1
fi

# Prints the findings of reports ("path:line:col: severity: text [check]")
# that are not in an excluded file, with paths relative to the root, once
# each. A report named after its translation unit (clang-tidy/<tu>.log)
# charges the findings it has outside the tree (an analyzer path that ends
# in an Eigen header) to that unit.
findings() {
    python3 - "$root" "${#excluded[@]}" "${excluded[@]}" "$@" <<'EOF'
import os, re, sys
root, count = sys.argv[1], int(sys.argv[2])
excluded, reports = set(sys.argv[3:3 + count]), sys.argv[3 + count:]
units = {path.replace("/", "_") + ".log" for path in excluded}
finding = re.compile(r"^(?P<path>[^:\s][^:]*):(?P<line>\d+):(?:\d+:)? "
                     r"(?:warning|error|style|performance|portability|information): .*\[[^\]]+\]$")
seen = []
for report in reports:
    unit_excluded = os.path.basename(report) in units
    for line in open(report, errors="replace"):
        line = line.rstrip("\n")
        m = finding.match(line)
        if not m:
            continue
        path = os.path.normpath(os.path.join(root, m["path"]))
        if path.startswith(root + "/"):
            path = os.path.relpath(path, root)
            if path in excluded:
                continue
        elif unit_excluded:
            continue
        line = path + line[len(m["path"]):]
        if line not in seen:
            seen.append(line)
print("\n".join(seen), end="\n" if seen else "")
EOF
}

failed=0

run_clang_tidy() {
    local report="$build/clang-tidy.txt" logs="$build/clang-tidy"
    rm -rf "$logs"
    mkdir -p "$logs"
    echo "static-analysis: clang-tidy on ${#sources[@]} files, $jobs at a time" >&2
    # One log per file; a clang-tidy that fails without printing a finding
    # (a crash, a file that does not compile) is a failure too.
    printf '%s\n' "${sources[@]}" | (cd "$root" && xargs -P "$jobs" -I{} sh -c '
        log="$1/$(echo "$2" | tr / _).log"
        if clang-tidy -p "$3" --quiet "$2" >"$log" 2>&1; then :; else echo "clang-tidy exit status $?" >>"$log"; fi
    ' _ "$logs" {} "$build")
    cat "$logs"/*.log >"$report"
    local found broken
    found="$(findings "$logs"/*.log)"
    broken="$(grep -L -E '^[^:]+:[0-9]+:[0-9]+: (warning|error): ' "$logs"/*.log | xargs -r grep -l 'clang-tidy exit status' || true)"
    if [ -n "$found" ]; then
        echo "$found"
        echo "static-analysis: clang-tidy: $(echo "$found" | grep -c ': \(warning\|error\): ') findings (full output: $report)" >&2
        failed=1
    fi
    if [ -n "$broken" ]; then
        echo "static-analysis: clang-tidy failed without a finding on: $broken" >&2
        failed=1
    fi
    [ -n "$found$broken" ] || echo "static-analysis: clang-tidy: clean" >&2
}

run_cppcheck() {
    local report="$build/cppcheck.txt"
    mkdir -p "$build/cppcheck-cache"
    echo "static-analysis: cppcheck on ${#sources[@]} files" >&2
    # Only the project's headers: cppcheck checks our code, not glibc's or
    # Eigen's. EIGENTRACK_HAVE_LIBCAMERA as in a host build with libcamera.
    (cd "$root" && cppcheck --std=c++17 --language=c++ --library=posix \
        --enable=warning,style,performance,portability --inline-suppr \
        --suppressions-list=tools/static-analysis/cppcheck-suppressions.txt \
        -I core/include -I hal/include -I firmware/include -DEIGENTRACK_HAVE_LIBCAMERA=1 \
        --cppcheck-build-dir="$build/cppcheck-cache" -j "$jobs" --quiet --error-exitcode=0 \
        --template='{file}:{line}:{column}: {severity}: {message} [{id}]' \
        "${sources[@]}") >"$report" 2>&1 || { cat "$report"; echo "static-analysis: cppcheck failed" >&2; failed=1; }
    local found
    found="$(findings "$report")"
    if [ -n "$found" ]; then
        echo "$found"
        echo "static-analysis: cppcheck: $(echo "$found" | wc -l) findings (full output: $report)" >&2
        failed=1
    else
        echo "static-analysis: cppcheck: clean" >&2
    fi
}

if [ ${#excluded[@]} -gt 0 ]; then
    echo "static-analysis: findings in ${#excluded[@]} files being rewritten do not count (excluded=... in $0)" >&2
fi
case "$what" in
    all) run_cppcheck; run_clang_tidy ;;
    clang-tidy) run_clang_tidy ;;
    cppcheck) run_cppcheck ;;
esac
exit "$failed"
