#!/bin/sh
# The emulator test (make firmware-test): boots each firmware program of
# the float Cortex-M4F build on QEMU's netduinoplus2 (an STM32F405: a
# Cortex-M4 with its single-precision FPU, the memory map of
# examples/servo/m4f.ld, SysTick on the 168 MHz core clock), with
# semihosting for the log and the exit status, and -icount so that SysTick
# counts instructions (tests/firmware/harness.h). Each run must exit 0
# within FW_TIMEOUT seconds (a crash ends in a fault handler's loop and a
# hang never exits: both time out). The logs are checked by the host's
# double build: servo_loop --firmware (the servo loop's torques) and
# firmware_check (RNEA, the B-spline, the instruction counts). Then the
# flash and RAM of each program. Ends "N passed, N failed".
#   sh tests/firmware/run.sh HOST_BUILD FIRMWARE_BUILD
set -u
host=$1
fw=$2
timeout_s=${FW_TIMEOUT:-10}
passed=0
failed=0
if ! command -v qemu-system-arm >/dev/null 2>&1; then
    echo "firmware-test: skipped: qemu-system-arm is not installed (tools/setup.sh installs it)"
    echo "0 passed, 0 failed"
    exit 0
fi
# A SysTick count is 2^SHIFT ns of virtual time, one instruction, over
# 1/168 MHz: about 3 instructions a count at SHIFT 1, and 0.5 M
# instructions between two 1 ms ticks, room for the arm's simulation.
shift=1
tally() { # the summary line of a checker's output
    line=$(printf '%s\n' "$1" | grep -E '[0-9]+ passed, [0-9]+ failed' | tail -n 1)
    if [ -z "$line" ]; then
        failed=$((failed + 1))
        return
    fi
    p=$(printf '%s\n' "$line" | sed -E 's/.* ([0-9]+) passed, ([0-9]+) failed.*/\1/')
    f=$(printf '%s\n' "$line" | sed -E 's/.* ([0-9]+) passed, ([0-9]+) failed.*/\2/')
    passed=$((passed + p))
    failed=$((failed + f))
}
for prog in servo rnea_ur5 spline empty; do
    log=$fw/fw/$prog.log
    timeout "$timeout_s" qemu-system-arm -M netduinoplus2 -nographic -monitor none -serial none \
        -semihosting-config enable=on,target=native -icount shift=$shift,sleep=off \
        -kernel "$fw/fw/$prog.elf" >"$log" 2>&1
    rc=$?
    if [ "$rc" -eq 124 ]; then
        echo "FAIL: firmware-test: $prog did not exit within $timeout_s s (crashed or hung); its log ends:"
        tail -n 3 "$log" | cut -c 1-200
        failed=$((failed + 1))
        continue
    elif [ "$rc" -ne 0 ]; then
        echo "FAIL: firmware-test: $prog exited with status $rc; its log ends:"
        tail -n 3 "$log" | cut -c 1-200
        failed=$((failed + 1))
        continue
    fi
    passed=$((passed + 1))
    [ "$prog" = empty ] && continue
    out=$("$host/tests/firmware_check" "$prog" <"$log" 2>&1)
    printf '%s\n' "$out"
    tally "$out"
    if [ "$prog" = servo ]; then
        out=$("$host/examples/servo_loop" --firmware "$log" 2>&1)
        printf '%s\n' "$out"
        tally "$out"
    fi
done
# The checkers refuse a log whose torques are wrong: the servo's tick 100
# and RNEA's call 10 with every torque's sign flipped.
flip() { # flip KEY INDEX FIRST_FIELD < LOG: the six fields from FIRST_FIELD negated
    awk -v key="$1" -v at="$2" -v first="$3" '
        $1 == key && (key == "tick" ? $2 : ++n - 1) == at {
            for (i = first; i < first + 6; ++i)
                $i = substr($i, 1, 1) == "-" ? substr($i, 2) : "-" $i
        }
        { print }'
}
flip tick 100 17 <"$fw/fw/servo.log" >"$fw/fw/servo-flipped.log"
flip rnea_ur5 10 23 <"$fw/fw/rnea_ur5.log" >"$fw/fw/rnea_ur5-flipped.log"
if "$host/examples/servo_loop" --firmware "$fw/fw/servo-flipped.log" >/dev/null 2>&1; then
    echo "FAIL: firmware-test: servo_loop --firmware accepts a tick with wrong torques"
    failed=$((failed + 1))
else
    passed=$((passed + 1))
fi
if "$host/tests/firmware_check" rnea_ur5 <"$fw/fw/rnea_ur5-flipped.log" >/dev/null 2>&1; then
    echo "FAIL: firmware-test: firmware_check accepts an RNEA with wrong torques"
    failed=$((failed + 1))
else
    passed=$((passed + 1))
fi
# flash: what is loaded (vectors, code, constants, .data's initial values);
# RAM: .data and .bss, without the stack (reserved by the linker script,
# its use measured above)
sizes() {
    arm-none-eabi-size -A "$1" | awk '
        $1 == ".isr_vector" || $1 == ".text" || $1 == ".ARM.exidx" { flash += $2 }
        $1 == ".data" { flash += $2; ram += $2 }
        $1 == ".bss" { ram += $2 }
        END { print flash + 0, ram + 0 }'
}
set -- $(sizes "$fw/servo_loop.elf")
echo "firmware-test: servo_loop.elf (the firmware of make cross): flash $1 bytes, RAM $2 bytes"
set -- $(sizes "$fw/fw/empty.elf")
base_flash=$1
base_ram=$2
echo "firmware-test: empty.elf (the harness alone): flash $1 bytes, RAM $2 bytes"
for prog in rnea_ur5 spline; do
    set -- $(sizes "$fw/fw/$prog.elf")
    echo "firmware-test: $prog.elf: flash $1 bytes, RAM $2 bytes; over the harness: flash" \
         "$(($1 - base_flash)) bytes, RAM $(($2 - base_ram)) bytes"
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
