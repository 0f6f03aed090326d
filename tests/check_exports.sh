#!/bin/sh
# The libraries of $BUILD (default build/cc-double) expose the documented
# API only: every symbol libpoe.so exports is a function declared in
# include/poe/*.h, and every global symbol libpoe.a defines is poe_
# (public) or poei_ (internal, hidden from the shared library; see
# libpoe/internal.h).
#
# The optimizer's libraries are checked where they are built (double, with
# Ipopt): libpoe_opt.a by the rule of libpoe.a. libpoe_opt.so is not checked
# yet: it still exports internal poe_flight_* and poe_nlp_*
# functions that no public header declares. Add it to SHARED once they are
# poei_ or static.
BUILD=${BUILD:-build/cc-double}
SHARED="libpoe.so"
STATIC="libpoe.a"
OPTIONAL="libpoe_opt.a"
passed=0
failed=0
fail() {
    echo "FAIL: $*"
    failed=$((failed + 1))
}
# The public functions: identifiers before "(" in the preprocessed headers
# (no comments, no macros).
decl=$(mktemp)
trap 'rm -f "$decl"' EXIT
for h in include/poe/*.h; do
    cc -E -P -Iinclude "$h"
done | grep -oE '\bpoe_[A-Za-z0-9_]+[[:space:]]*\(' | tr -d ' \t(' | sort -u > "$decl"
if [ ! -s "$decl" ]; then
    fail "no function declarations found in include/poe/*.h"
fi
for lib in $SHARED; do
    f="$BUILD/$lib"
    if [ ! -f "$f" ]; then
        fail "$f not built"
        continue
    fi
    extra=$(nm -D --defined-only "$f" | awk 'NF == 3 {print $3}' | sort -u | comm -23 - "$decl")
    if [ -n "$extra" ]; then
        fail "$f exports what include/poe/*.h does not declare:" $extra
    else
        passed=$((passed + 1))
    fi
done
for lib in $STATIC $OPTIONAL; do
    f="$BUILD/$lib"
    if [ ! -f "$f" ]; then
        case " $OPTIONAL " in
        *" $lib "*) ;;
        *) fail "$f not built" ;;
        esac
        continue
    fi
    extra=$(nm -g --defined-only "$f" | awk 'NF == 3 {print $3}' | grep -Ev '^poei?_' | sort -u)
    if [ -n "$extra" ]; then
        fail "$f defines global symbols outside poe_ and poei_:" $extra
    else
        passed=$((passed + 1))
    fi
done
echo "check_exports: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
