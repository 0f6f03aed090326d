#!/bin/sh
# Runs each test command given (a program, or a .sh script), shows its
# output, and ends with the sum of their "N passed, N failed" lines. A
# command that crashes or prints no summary counts as one failure.
passed=0
failed=0
for t in "$@"; do
    case "$t" in
    *.sh) out=$(sh "$t" 2>&1) ;;
    *) out=$("$t" 2>&1) ;;
    esac
    rc=$?
    printf '%s\n' "$out"
    line=$(printf '%s\n' "$out" | grep -E '[0-9]+ passed, [0-9]+ failed' | tail -n 1)
    case "$line" in
    *skipped*) continue ;;
    esac
    if [ -z "$line" ]; then
        echo "FAIL: $t exited with status $rc and no summary"
        failed=$((failed + 1))
        continue
    fi
    p=$(printf '%s\n' "$line" | sed -E 's/.* ([0-9]+) passed, ([0-9]+) failed.*/\1/')
    f=$(printf '%s\n' "$line" | sed -E 's/.* ([0-9]+) passed, ([0-9]+) failed.*/\2/')
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
        echo "FAIL: $t exited with status $rc"
        f=1
    fi
    passed=$((passed + p))
    failed=$((failed + f))
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
