/* path.h - the servo loop's desired motion: a quintic B-spline over
 * SERVO_PATH_T seconds, at rest at both ends (the first and the last three
 * control points repeat the end configurations); a plan such as `poe solve`
 * writes. Rows: control points, columns: joints 1..6 [rad].
 *
 * The firmware, its host test, make servo-count and the emulator test
 * (make firmware-test) read the motion from this header only: another
 * plan is this header with other values, or one that includes a
 * generated header and defines these names from it. */
#ifndef SERVO_PATH_H_INCLUDED
#define SERVO_PATH_H_INCLUDED

#include "poe/config.h"

#define SERVO_PATH_DEGREE 5   /* 5: quintic, 3: cubic */
#define SERVO_PATH_JOINTS 6
#define SERVO_PATH_POINTS 10  /* control points per joint */
#define SERVO_PATH_T ((poe_real)2)

static const poe_real servo_path[SERVO_PATH_POINTS * SERVO_PATH_JOINTS] = {
    0, -0.8, 0.2, 0, 0.6, 0,
    0, -0.8, 0.2, 0, 0.6, 0,
    0, -0.8, 0.2, 0, 0.6, 0,
    0.2, -0.7, 0.06, 0.18, 0.42, 0.24,
    0.4, -0.4, -0.08, 0.36, 0.24, 0.48,
    0.6, -0.3, -0.22, 0.54, 0.06, 0.72,
    0.8, -0.3, -0.36, 0.72, -0.12, 0.96,
    1.0, -0.3, -0.5, 0.9, -0.3, 1.2,
    1.0, -0.3, -0.5, 0.9, -0.3, 1.2,
    1.0, -0.3, -0.5, 0.9, -0.3, 1.2,
};

#endif
