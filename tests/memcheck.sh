#!/bin/sh
# Runs each test program under valgrind memcheck (make memcheck): a test
# passes if valgrind reports no error (invalid reads or writes, uses of
# uninitialized values, bad frees, definite leaks) and the program's own
# checks pass. MEMCHECK_JOBS programs run at once (default: the cores);
# their reports follow in the order given. Ends with "N passed, N failed"
# (one per program).
#   sh tests/memcheck.sh PROGRAM...
if ! command -v valgrind >/dev/null 2>&1; then
    echo "memcheck: 0 passed, 0 failed, skipped (valgrind not installed)"
    exit 0
fi
if [ "$1" = "--one" ]; then # one program; its report into $2.memcheck.report
    t=$2
    log=$t.memcheck.log
    start=$(date +%s)
    valgrind --tool=memcheck --error-exitcode=99 --leak-check=full \
        --errors-for-leak-kinds=definite --show-leak-kinds=definite \
        --suppressions=tests/memcheck.supp --log-file="$log" "$t" >"$t.memcheck.out" 2>&1
    rc=$?
    took=$(($(date +%s) - start))
    errors=$(sed -n 's/.*ERROR SUMMARY: \([0-9]*\) errors.*/\1/p' "$log" | tail -n 1)
    summary=$(grep -E '[0-9]+ passed, [0-9]+ failed' "$t.memcheck.out" | tail -n 1)
    if [ "$rc" -eq 0 ] && [ "${errors:-1}" -eq 0 ]; then
        echo "memcheck: $(basename "$t"): 0 errors ($summary; ${took} s)" >"$t.memcheck.report"
    else
        {
            grep -E '^==[0-9]+== (Invalid|Conditional|Use of|Mismatched|[0-9,]+ bytes in)' \
                "$log" | head -n 10
            echo "FAIL: memcheck: $(basename "$t"): ${errors:-?} errors, exit $rc (log $log)"
        } >"$t.memcheck.report"
    fi
    exit 0
fi
jobs=${MEMCHECK_JOBS:-$(nproc 2>/dev/null || echo 1)}
for t in "$@"; do
    rm -f "$t.memcheck.report"
done
printf '%s\n' "$@" | xargs -P "$jobs" -I {} sh "$0" --one {}
passed=0
failed=0
for t in "$@"; do
    if [ -f "$t.memcheck.report" ]; then
        cat "$t.memcheck.report"
    else
        echo "FAIL: memcheck: $(basename "$t"): no report"
    fi
    if grep -q '^FAIL: ' "$t.memcheck.report" 2>/dev/null || [ ! -f "$t.memcheck.report" ]; then
        failed=$((failed + 1))
    else
        passed=$((passed + 1))
    fi
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
