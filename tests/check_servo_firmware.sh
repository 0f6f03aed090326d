#!/bin/sh
# The servo loop firmware (examples/servo_loop.c for a Cortex-M4F, make
# cross) links against newlib-nano with no heap: its map file and symbol
# table name no allocator (malloc, free, calloc, realloc, their _r forms,
# _sbrk), no stdio, no double-precision helper (a float build), and it has
# its vector table at the start of flash with the SysTick handler in it.
if ! command -v arm-none-eabi-gcc >/dev/null 2>&1; then
    echo "check_servo_firmware: skipped (arm-none-eabi-gcc not installed)"
    exit 0
fi
dir=build/cross-m4f-servo
elf=$dir/servo_loop.elf
map=$dir/servo_loop.map
mkdir -p build && make -s cross >/dev/null 2>build/cross-servo.log || {
    cat build/cross-servo.log
    echo "check_servo_firmware: 0 passed, 1 failed"
    exit 1
}
rm -f build/cross-servo.log
passed=0
failed=0
ok() { passed=$((passed + 1)); }
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
alloc='(^|[^A-Za-z0-9_])_?(malloc|free|calloc|realloc|_malloc_r|_free_r|_calloc_r|_realloc_r|_sbrk|_sbrk_r|sbrk)([^A-Za-z0-9_]|$)'
if grep -Eq "$alloc" "$map"; then
    fail "the map file names an allocator:" $(grep -Eo "$alloc" "$map" | sort -u)
else
    ok
fi
syms=$(arm-none-eabi-nm "$elf" | awk '{print $NF}')
bad=$(printf '%s\n' "$syms" | grep -E '^_?(malloc|free|calloc|realloc|_sbrk|_sbrk_r|_malloc_r|_free_r)$')
[ -z "$bad" ] && ok || fail "the firmware has" $bad
bad=$(printf '%s\n' "$syms" | grep -E '^(printf|puts|fwrite|_write|__aeabi_d[a-z0-9]*|__adddf3|__muldf3)$')
[ -z "$bad" ] && ok || fail "the float firmware has" $bad
vec=$(arm-none-eabi-nm "$elf" | awk '$3 == "vectors" {print $1}')
[ "$vec" = 08000000 ] && ok || fail "vector table at 0x$vec, want 0x08000000"
printf '%s\n' "$syms" | grep -qx SysTick_Handler && ok || fail "no SysTick_Handler"
set -- $(arm-none-eabi-size "$elf" | awk 'NR == 2 {print $1, $2, $3}')
echo "check_servo_firmware: $elf: flash $(($1 + $2)) bytes, RAM $(($2 + $3)) bytes (8 KiB stack included)"
echo "check_servo_firmware: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
