#!/bin/sh
# Runs the fuzz targets for a bounded time (make fuzz; see README.md here).
#   sh tests/fuzz/run.sh FUZZ_BUILD PYTHONPATH SECONDS NAME...
#   sh tests/fuzz/run.sh --merge FUZZ_BUILD PYTHONPATH 0 NAME...
# NAME is a C target (FUZZ_BUILD/fuzz/fuzz_NAME, libFuzzer) or urdf (the
# Python harness tests/fuzz/fuzz_urdf.py with the package on PYTHONPATH).
# Each run starts from tests/fuzz/corpus/NAME and writes new inputs to
# build/fuzz/corpus/NAME; a crash is saved as build/fuzz/crash-NAME-*.
# Prints, per target, the executions run and whether it crashed, and ends
# with "N passed, N failed" (a target that crashes is one failure).
# --merge: minimizes build/fuzz/corpus/NAME and the committed corpus into
# tests/fuzz/corpus/NAME (commit the result).
set -u
merge=0
if [ "${1:-}" = --merge ]; then
    merge=1
    shift
fi
build=$1 pypath=$2 seconds=$3
shift 3
work=build/fuzz
mkdir -p "$work"
passed=0
failed=0
for name in "$@"; do
    seeds=tests/fuzz/corpus/$name
    new=$work/corpus/$name
    mkdir -p "$new" "$seeds"
    dict=""
    [ -f "tests/fuzz/$name.dict" ] && dict="-dict=tests/fuzz/$name.dict"
    if [ "$name" = urdf ]; then
        run() { PYTHONPATH="$pypath" python3 tests/fuzz/fuzz_urdf.py "$@"; }
    else
        bin=$build/fuzz/fuzz_$name
        if [ ! -x "$bin" ]; then
            echo "FAIL: fuzz_$name: $bin not built (make fuzz-build)"
            failed=$((failed + 1))
            continue
        fi
        run() { "$bin" "$@"; }
    fi
    log=$work/$name.log
    if [ "$merge" = 1 ]; then
        tmp=$work/merge-$name
        rm -rf "$tmp" && mkdir -p "$tmp"
        run -merge=1 $dict "$tmp" "$seeds" "$new" >"$log" 2>&1
        rc=$?
        if [ "$rc" -eq 0 ] && [ -n "$(ls "$tmp")" ]; then
            rm -f "$seeds"/* && cp "$tmp"/* "$seeds"/
            echo "fuzz_$name: corpus merged into $seeds ($(ls "$seeds" | wc -l) inputs)"
            passed=$((passed + 1))
        else
            tail -n 20 "$log"
            echo "FAIL: fuzz_$name: merge failed (log $log)"
            failed=$((failed + 1))
        fi
        continue
    fi
    start=$(date +%s)
    run -max_total_time="$seconds" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048 \
        -artifact_prefix="$work/crash-$name-" $dict "$new" "$seeds" >"$log" 2>&1
    rc=$?
    took=$(($(date +%s) - start))
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    [ -n "$execs" ] || execs=$(sed -n 's/^#\([0-9]*\).*DONE.*/\1/p' "$log" | tail -n 1)
    if [ "$rc" -eq 0 ]; then
        echo "fuzz_$name: ${execs:-?} executions in ${took} s, no crash"
        passed=$((passed + 1))
    else
        grep -E 'ERROR|invariant broken|runtime error|Traceback|Error:|Test unit written' "$log" |
            head -n 20
        echo "FAIL: fuzz_$name crashed after ${execs:-?} executions (exit $rc; log $log)"
        echo "      fix it, then keep the input in tests/fuzz/regressions/$name/"
        failed=$((failed + 1))
    fi
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
