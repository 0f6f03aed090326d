#!/bin/sh
# The whole suite: double and float, gcc and clang, and the C tests under
# AddressSanitizer + UBSan. Ends with the sum of their summaries.
passed=0
failed=0
run() {
    echo "== make $*"
    out=$(make -s "$@" 2>&1)
    rc=$?
    printf '%s\n' "$out"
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
run FLOAT=1 test
run CC=clang test
run sanitize
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
