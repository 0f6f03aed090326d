/* empty.c - the emulator test's harness alone (make firmware-test): its
 * flash and RAM are what the other programs' sizes include besides the code
 * they measure; it logs the calibration and exits 0. */
#include "harness.h"

int main(void)
{
    fw_start();
    fw_counter_start();
    fw_calibrate();
    fw_exit(0);
    return 0;
}
