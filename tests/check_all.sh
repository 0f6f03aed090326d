#!/bin/sh
# The whole suite: double and float, gcc and clang, the C tests under
# AddressSanitizer + UBSan and under valgrind memcheck, the firmware on an
# emulated Cortex-M4F, a short fuzzing run of every fuzz target
# (FUZZ_SECONDS, default 10 s each), and the Python tests with the extension
# built with AddressSanitizer. Ends with the sum of their summaries.
passed=0
failed=0
run() {
    echo "== make $*"
    start=$(date +%s)
    out=$(make -s "$@" 2>&1)
    rc=$?
    printf '%s\n' "$out"
    echo "== make $*: $(($(date +%s) - start)) s"
    line=$(printf '%s\n' "$out" | grep -E '^[0-9]+ passed, [0-9]+ failed$' | tail -n 1)
    if [ -z "$line" ]; then
        echo "FAIL: make $* exited with status $rc and no summary"
        failed=$((failed + 1))
        return
    fi
    passed=$((passed + ${line%% passed*}))
    f=${line#*passed, }
    failed=$((failed + ${f%% failed}))
}
run test
run firmware-test
run FLOAT=1 test
run CC=clang test
run sanitize
run fuzz FUZZ_SECONDS="${FUZZ_SECONDS:-10}"
run memcheck
run test-py-asan
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
