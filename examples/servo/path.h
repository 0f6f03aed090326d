/* SERVO_PATH: the servo loop's desired motion, in the layout that
 * poe export-motion --format c --name SERVO_PATH writes: a plan that
 * `poe solve` found replaces it with
 *   poe export-motion RESULT.npz --format c --name SERVO_PATH -o examples/servo/path.h
 * This one is written by hand: a quintic B-spline over 2 s, at rest at both
 * ends, for the Puma 762 (servo/puma762.h).
 *
 * The names SERVO_PATH_...: DEGREE, N joints, M control points, T the duration
 * [s], JOINT_NAMES, and P, the control points of a clamped uniform B-spline
 * over [0, T], row-major: P[i * N + j] is control point i of joint j. The
 * motion is at rest at an end where (degree + 1) / 2 rows repeat. Joints:
 *    0  joint1  [rad]
 *    1  joint2  [rad]
 *    2  joint3  [rad]
 *    3  joint4  [rad]
 *    4  joint5  [rad]
 *    5  joint6  [rad]
 *
 * The firmware, its host test, make servo-count and the emulator test
 * (make firmware-test) read the motion from this header only. */
#ifndef SERVO_PATH_H_INCLUDED
#define SERVO_PATH_H_INCLUDED

#include "poe/config.h"

#define SERVO_PATH_DEGREE 5
#define SERVO_PATH_N 6
#define SERVO_PATH_M 10
#define SERVO_PATH_T ((poe_real)2)
#define SERVO_PATH_JOINT_NAMES {"joint1", "joint2", "joint3", "joint4", "joint5", "joint6"}

static const poe_real SERVO_PATH_P[SERVO_PATH_M * SERVO_PATH_N] = {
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
