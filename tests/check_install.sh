#!/bin/sh
# `make install` into a staging directory, then build and run a program
# against the installed headers and library through pkg-config alone.
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
passed=0
failed=0
# a plain build of the library, whatever variables an enclosing make passes
if env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make -s install BUILD=build/install CC=cc FLOAT=0 \
       EXTRA_CFLAGS= PREFIX=/opt/poe DESTDIR="$stage" >"$stage/log" 2>&1; then
    passed=$((passed + 1))
else
    cat "$stage/log"
    echo "FAIL: make install"
    failed=$((failed + 1))
fi
for f in include/poe/poe.h lib/libpoe.a lib/libpoe.so lib/pkgconfig/poe.pc; do
    if [ -e "$stage/opt/poe/$f" ]; then passed=$((passed + 1)); else
        echo "FAIL: make install did not install $f"
        failed=$((failed + 1))
    fi
done
# pkg-config with the staged prefix (as if installed there)
flags=$(PKG_CONFIG_PATH="$stage/opt/poe/lib/pkgconfig" \
        pkg-config --define-variable=prefix="$stage/opt/poe" --cflags --libs --static poe)
if cc -std=c99 examples/dynamics_tour.c $flags -o "$stage/tour" &&
   LD_LIBRARY_PATH="$stage/opt/poe/lib" "$stage/tour" | grep -q "gravity torque"; then
    passed=$((passed + 1))
else
    echo "FAIL: a program built with pkg-config --cflags --libs poe against the install"
    failed=$((failed + 1))
fi
echo "check_install: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
