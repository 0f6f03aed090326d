#!/bin/sh
# Instructions per tick of the servo loop (examples/servo_loop.c) on the
# host, by callgrind: one dump per call of servo_tick (--dump-after) with
# only its instructions collected (--toggle-collect), over a whole motion
# (TICKS ticks of 1 ms: the 2 s spline and a hold after it), and the worst,
# mean and best of them. LD_BIND_NOW=1 keeps the dynamic linker's first-call
# binding of libm out of the first tick.
#   sh tools/servo_count.sh BUILD [TICKS]
set -eu
build=$1
ticks=${2:-3000}
bin=$build/examples/servo_loop
out=$build/servo-count
if ! command -v valgrind >/dev/null 2>&1; then
    echo "servo-count: valgrind not installed"
    exit 1
fi
rm -rf "$out" && mkdir -p "$out"
LD_BIND_NOW=1 valgrind --tool=callgrind --toggle-collect=servo_tick --dump-after=servo_tick \
    --dump-instr=no --callgrind-out-file="$out/cg.out" "$bin" --ticks "$ticks" \
    >"$out/run.log" 2>&1 || { cat "$out/run.log"; exit 1; }
# cg.out.N for the Nth tick; cg.out itself holds what ran after the last one
for f in "$out"/cg.out.*; do
    sed -n 's/^totals: *//p' "$f"
done | awk -v ticks="$ticks" -v cc="$(basename "$build")" '
    { n++; s += $1; if (n == 1 || $1 > max) max = $1; if (n == 1 || $1 < min) min = $1 }
    END {
        if (n != ticks) { printf "servo-count: %d dumps for %d ticks\n", n, ticks; exit 1 }
        printf "servo_tick (6R Puma 762, %s): worst %d, mean %.0f, best %d instructions ", cc, max, s / n, min
        printf "per tick over %d ticks\n", n
    }'
rm -f "$out"/cg.out*
