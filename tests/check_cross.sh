#!/bin/sh
# The firmware builds reference nothing but libm and compiler helpers: builds
# `make cross` and lists the undefined symbols of every object (nm -u). The
# Cortex-M4F build is float: a soft-double helper (__aeabi_d*) or a double
# libm function there means a double slipped into the float build.
if ! command -v arm-none-eabi-gcc >/dev/null 2>&1; then
    echo "check_cross: skipped (arm-none-eabi-gcc not installed)"
    exit 0
fi
mkdir -p build && make -s cross >/dev/null 2>build/cross.log || {
    cat build/cross.log
    echo "check_cross: 0 passed, 1 failed"
    exit 1
}
rm -f build/cross.log
passed=0
failed=0
# libm (both precisions), the memory functions GCC may call for struct
# copies (freestanding C requires them), and the ARM EABI runtime.
allowed_m7='^(sin|cos|sqrt|fabs|fmax|atan2|tanh|memcpy|memset|memmove|__aeabi_.*)$'
allowed_m4f='^(sinf|cosf|sqrtf|fabsf|fmaxf|atan2f|tanhf|memcpy|memset|memmove|__aeabi_[^d].*)$'
for target in m4f m7; do
    eval allowed=\$allowed_$target
    lib="build/cross-$target/libpoe.a"
    arm-none-eabi-nm --defined-only "$lib" | awk 'NF == 3 {print $3}' | sort -u > "$lib.defined"
    bad=$(arm-none-eabi-nm -u "$lib" | awk 'NF == 2 {print $2}' | sort -u |
          comm -23 - "$lib.defined" | grep -Ev "$allowed")
    if [ -n "$bad" ]; then
        echo "FAIL: $target objects reference:" $bad
        failed=$((failed + 1))
    else
        passed=$((passed + 1))
    fi
done
echo "check_cross: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
