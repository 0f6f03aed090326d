/* poepy.h - the glue between the Python package (poe, cffi) and the core.
 *
 * One loop over N states per algorithm: the states are the rows of (N, n)
 * arrays, row-major; each loop checks that every input value is finite,
 * calls the core once per row (inverse dynamics: POE_LANES rows per call)
 * and, on failure, returns where it failed as one number (see below), so
 * that Python can say what and where without a second pass over the data.
 * cffi releases the GIL during every call: each loop runs under the lock of
 * its Model, which also owns the Model's scratch for the batch form of
 * inverse dynamics.
 *
 * A failure code (long long, 0: success) packs, from bit 0: the poe_status
 * (8 bits), arg + 1 (8 bits; the index of the non-finite input argument, 0
 * when the core call itself failed), col + 1 (16 bits; the entry of that
 * argument's row) and row + 1 (the state, from bit 32).
 *
 * This header is read by cffi as well (poe_build.py feeds its preprocessor
 * output to cdef): no system headers, no macros other than integer
 * constants. */
#ifndef POEPY_H
#define POEPY_H

#include "poe/poe.h"

/* A Model's lock (a mutex) and its batch scratch; NULL if out of memory. */
typedef struct poepy_lock poepy_lock;
poepy_lock *poepy_lock_new(void);
void poepy_lock_free(poepy_lock *l);

/* m->gravity = g, under the lock. */
void poepy_set_gravity(poepy_lock *l, poe_model *m, const double g[3]);

/* The loops over N states: tau (N x n) = RNEA, gravity torque; the
 * derivatives and the mass matrix (N x n x n each); qdd = ABA and its
 * derivatives (N x n x n each: dqdd/dq, dqdd/dqd, M^-1); the pose H
 * (N x 4 x 4) and the Jacobian J (N x 6 x n) of the frame `offset` on link
 * `link` (-1: the base). Each returns 0 or a failure code. */
long long poepy_rnea(poepy_lock *l, const poe_model *m, poe_data *d, int N, const double *q,
                     const double *qd, const double *qdd, double *tau);
long long poepy_gravity_torque(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                               const double *q, double *tau);
long long poepy_rnea_derivatives(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                                 const double *q, const double *qd, const double *qdd,
                                 double *dtau_dq, double *dtau_dqd, double *dtau_dqdd);
long long poepy_crba(poepy_lock *l, const poe_model *m, poe_data *d, int N, const double *q,
                     double *M);
long long poepy_aba(poepy_lock *l, const poe_model *m, poe_data *d, int N, const double *q,
                    const double *qd, const double *tau, double *qdd);
long long poepy_aba_derivatives(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                                const double *q, const double *qd, const double *tau,
                                double *dqdd_dq, double *dqdd_dqd, double *Minv);
long long poepy_frame_pose(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                           const double *q, int link, const poe_transform *offset, double *H);
/* `point` in the frame `offset` (NULL: its origin); frame POE_FRAME_BODY is
 * expressed in the axes of that frame, not of the link carrying it. */
long long poepy_jacobian(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                         const double *q, int link, const poe_transform *offset,
                         const double *point, int frame, double *J);

/* The loops over N states of a closed chain (the loops of poe/loops.h;
 * k their rows): the constrained forward dynamics, qdd (N x n) and the cut
 * wrenches w (N x count x 6); the closure error e (N x k) and, unless NULL,
 * its derivative dedq (N x k x n); the loops' Jacobian J (N x k x n). */
long long poepy_constrained_fd(poepy_lock *l, const poe_model *m, poe_data *d,
                               const poe_loop *loops, int count, int N, const double *q,
                               const double *qd, const double *tau, double alpha, double beta,
                               double *qdd, double *w);
long long poepy_loop_error(poepy_lock *l, const poe_model *m, poe_data *d, const poe_loop *loops,
                           int count, int N, const double *q, double *e, double *dedq);
long long poepy_loop_jacobian(poepy_lock *l, const poe_model *m, poe_data *d,
                              const poe_loop *loops, int count, int N, const double *q,
                              double *J);
/* tau (N x n) = RNEA with the external wrenches fext (N x n x 6, row i of
 * a state the wrench on link i in frame i, as poe_rnea_fext); a non-finite
 * wrench is argument 3, its entry counted over the state's 6 n values. */
long long poepy_rnea_fext(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                          const double *q, const double *qd, const double *qdd,
                          const double *fext, double *tau);
/* The centre of mass c (N x 3) and its Jacobian Jc (N x 3 x n; NULL: not
 * computed), poe_center_of_mass. */
long long poepy_center_of_mass(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                               const double *q, double *c, double *Jc);

/* The batch form of poepy_rnea (N >= 2) runs the best build of
 * poe_rnea_lanes the CPU has: 0 the core's (baseline flags), 1 AVX2 + FMA,
 * 2 AVX-512 (F, VL, DQ), each capped by poepy_set_batch_isa (for tests and
 * benchmarks; -1: poe_rnea row by row). Returns the build batches run now. */
int poepy_set_batch_isa(int cap);
/* The name of that build, for reports. */
const char *poepy_batch_kernel(void);
/* 1: batches on their caller's thread only; 2 (the default): batches of
 * POEPY_SHARE_ROWS states or more shared with a helper thread when the
 * process may use two CPUs. Returns the setting. */
int poepy_set_threads(int threads);
#define POEPY_SHARE_ROWS 512

/* q, qd, qdd, qddd (any NULL) of n curves at N times t in [0, T]: the
 * spline on its domain played over [0, T]. */
poe_status poepy_spline_sample(const poe_bspline *b, const double *P, int n, double T, int N,
                               const double *t, double *q, double *qd, double *qdd,
                               double *qddd);

/* poe_effort under the lock. */
poe_status poepy_effort(poepy_lock *l, const poe_model *m, poe_data *d, const poe_bspline *b,
                        const double *P, double T, const poe_effort_config *cfg,
                        poe_effort_value *out, double *dJ_dP, double *dJp_dP);

/* tau (N x n) += the drive terms of `a` (poe_actuator_torque) at each row
 * of qd and qdd (N x n; qdd may be NULL: zero acceleration). */
poe_status poepy_drive_torque(const poe_actuators *a, int n, int N, const double *qd,
                              const double *qdd, double *tau);

/* The inertia of link `link` of m plus `mass` times the unit inertia `unit`
 * (a payload whose inertia scales with its mass), under the lock. */
poe_status poepy_add_payload(poepy_lock *l, poe_model *m, int link, const poe_inertia *unit,
                             double mass);

#endif
