"""cffi builder (API mode, out-of-line) for poe._poe_cffi.

The extension compiles the repository's own C core (../../libpoe/*.c with
../../include) together with a thin glue layer, the C code below: one loop
per algorithm over N states (rows of (N, n) arrays), which checks that every
input value is finite, calls the core once per row, and on failure returns
which argument, row and column (or which row) it failed at, so that Python
can say what and where without a second pass over the data. Each loop runs
under the Model's mutex (cffi releases the GIL during calls).

Build with `pip install ./bindings/python` (or `pip install -e`); run from
any working directory: source paths are made relative to it, as setuptools
rejects absolute ones.
"""
from __future__ import annotations

import glob
import os

from cffi import FFI

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
LIBPOE = os.path.join(ROOT, "libpoe")
INCLUDE = os.path.join(ROOT, "include")

if not os.path.isfile(os.path.join(INCLUDE, "poe", "poe.h")):
    raise RuntimeError(
        f"poe's C sources are not at {ROOT}: build the Python package from a checkout of the "
        "repository (pip install ./bindings/python), not from a copy of bindings/python alone")


def _rel(path: str) -> str:
    return os.path.relpath(path, os.getcwd())


CDEF = r"""
typedef double poe_real;
#define POE_MAX_JOINTS ...
#define POE_MAX_BODIES ...

typedef enum poe_status {
    POE_OK = 0, POE_ERR_NULL, POE_ERR_SIZE, POE_ERR_PARENT, POE_ERR_AXIS, POE_ERR_TRANSFORM,
    POE_ERR_INERTIA, POE_ERR_TRIANGLE, POE_ERR_LIMITS, POE_ERR_NONFINITE, POE_ERR_SINGULAR,
    POE_ERR_ARGUMENT, POE_ERR_KNOTS, POE_STATUS_COUNT
} poe_status;
typedef enum poe_joint_type {
    POE_JOINT_REVOLUTE = 0, POE_JOINT_PRISMATIC = 1, POE_JOINT_FIXED = 2
} poe_joint_type;
typedef enum poe_frame { POE_FRAME_SPATIAL = 0, POE_FRAME_BODY = 1, POE_FRAME_WORLD = 2 } poe_frame;

typedef struct poe_transform { poe_real R[3][3]; poe_real p[3]; } poe_transform;
typedef struct poe_inertia { poe_real m; poe_real h[3]; poe_real I[6]; } poe_inertia;

typedef struct poe_model {
    int n;
    int parent[...];
    poe_transform M[...];
    poe_real S[...][6];
    poe_inertia G[...];
    poe_real lower[...];
    poe_real upper[...];
    poe_real velocity[...];
    poe_real effort[...];
    int passive[...];
    poe_real gravity[3];
    ...;
} poe_model;
typedef struct poe_data { ...; } poe_data;
typedef struct poe_builder { ...; } poe_builder;

const char *poe_status_string(poe_status s);
poe_status poe_config_check(int max_joints, int real_size);
poe_status poe_model_validate(const poe_model *m);
int poe_model_first_invalid_joint(const poe_model *m);

poe_status poe_inertia_from_com(poe_real m, const poe_transform *com, const poe_real Ic[6],
                                poe_inertia *G);
poe_status poe_builder_init(poe_builder *b, poe_model *model, const poe_real gravity[3]);
poe_status poe_builder_add(poe_builder *b, int parent, poe_joint_type type,
                           const poe_transform *M, const poe_real axis[3],
                           const poe_inertia *G, int *body);
poe_status poe_builder_set_limits(poe_builder *b, int body, poe_real lower, poe_real upper,
                                  poe_real velocity, poe_real effort);
poe_status poe_builder_frame(const poe_builder *b, int body, int *link, poe_transform *T);
poe_status poe_builder_finish(const poe_builder *b);

#define POE_MAX_CONTROL_POINTS ...
#define POE_MAX_DEGREE ...
#define POE_MAX_GAUSS_POINTS ...
typedef struct poe_bspline { int degree; int m; poe_real knots[...]; ...; } poe_bspline;
typedef struct poe_actuators {
    const poe_real *armature; const poe_real *viscous; const poe_real *coulomb; poe_real eps;
} poe_actuators;
typedef struct poe_effort_config {
    int points; const poe_real *weight; const poe_real *fext; const poe_actuators *actuators;
    const poe_model *dmodel;
} poe_effort_config;
typedef struct poe_effort_value {
    poe_real J; poe_real dJ_dT; poe_real dJ_dparam; poe_real Jp; poe_real dJp_dT;
    poe_real dJp_dparam;
} poe_effort_value;
poe_status poe_bspline_uniform(poe_bspline *b, int degree, int m, poe_real t0, poe_real t1);
poe_status poe_bspline_init(poe_bspline *b, int degree, int m, const poe_real *knots);
poe_status poe_bspline_basis(const poe_bspline *b, poe_real t, int nderiv, int *first,
                             poe_real *B);

/* The glue (see GLUE): a lock per Model, and one loop over N states per
 * algorithm; each returns 0 or an error code (see poepy_code). */
typedef struct poepy_lock { ...; } poepy_lock;
int poepy_lock_init(poepy_lock *l);
void poepy_lock_destroy(poepy_lock *l);
void poepy_set_gravity(poepy_lock *l, poe_model *m, const double g[3]);
int poepy_set_threads(int threads);
int poepy_set_batch_isa(int cap);
const char *poepy_batch_kernel(void);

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
long long poepy_frame_pose(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                           const double *q, int link, const poe_transform *offset, double *H);
long long poepy_jacobian(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                         const double *q, int link, const poe_transform *offset,
                         const double *point, int frame, double *J);
poe_status poepy_spline_sample(const poe_bspline *b, const double *P, int n, double T, int N,
                               const double *t, double *q, double *qd, double *qdd,
                               double *qddd);
poe_status poepy_effort(poepy_lock *l, const poe_model *m, poe_data *d, const poe_bspline *b,
                        const double *P, double T, const poe_effort_config *cfg,
                        poe_effort_value *out, double *dJ_dP, double *dJp_dP);
"""

GLUE = r"""
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include "poe/poe.h"

#ifdef POE_FLOAT
#error "the Python package works in double: build it without POE_FLOAT"
#endif

/* cffi releases the GIL during every call, so threads sharing one Model
 * would share its poe_data: each call holds the Model's mutex. The mutex
 * also guards the Model's scratch for the batch form of inverse_dynamics
 * (poe_rnea_lanes), allocated at its first use (see rnea_batch). */
typedef struct poepy_lock {
    pthread_mutex_t mutex;
    poe_lanes_data *lanes;
} poepy_lock;

int poepy_lock_init(poepy_lock *l)
{
    l->lanes = NULL;
    return pthread_mutex_init(&l->mutex, NULL);
}

void poepy_lock_destroy(poepy_lock *l)
{
    free(l->lanes);
    pthread_mutex_destroy(&l->mutex);
}

void poepy_set_gravity(poepy_lock *l, poe_model *m, const double g[3])
{
    pthread_mutex_lock(&l->mutex);
    m->gravity[0] = g[0];
    m->gravity[1] = g[1];
    m->gravity[2] = g[2];
    pthread_mutex_unlock(&l->mutex);
}

/* A failure as one number, so that concurrent calls need no shared error
 * record: the status in bits 0-7, then arg + 1 (the non-finite input
 * argument; 0: the core call failed) in bits 8-15, col + 1 in bits 16-31,
 * row + 1 (the state) from bit 32. */
static long long poepy_code(poe_status st, int arg, int row, int col)
{
    return (long long)st | (long long)(arg + 1) << 8 | (long long)(col + 1) << 16 |
           (long long)(row + 1) << 32;
}

/* The first non-finite value among the na inputs of row r (count values
 * each), as a failure code; 0 if all are finite. */
static long long poepy_check_row(const double *const *in, int na, int count, int r)
{
    int a, k;
    for (a = 0; a < na; ++a) {
        const double *x = in[a] + (size_t)r * count;
        for (k = 0; k < count; ++k)
            if (!isfinite(x[k]))
                return poepy_code(POE_ERR_NONFINITE, a, r, k);
    }
    return 0;
}

#define POEPY_FAIL(st, r) poepy_code((st), -1, (r), -1)

/* Rows r0..N-1, one poe_rnea each. */
static inline long long rnea_rows(const poe_model *m, poe_data *d, int r0, int N, const double *q,
                           const double *qd, const double *qdd, double *tau)
{
    const int n = m->n;
    const double *in[3];
    long long e;
    int r;
    in[0] = q; in[1] = qd; in[2] = qdd;
    for (r = r0; r < N; ++r) {
        const size_t o = (size_t)r * n;
        poe_status st;
        if ((e = poepy_check_row(in, 3, n, r)) != 0)
            return e;
        if ((st = poe_rnea(m, d, q + o, qd + o, qdd + o, tau + o)) != POE_OK)
            return POEPY_FAIL(st, r);
    }
    return 0;
}

/* The batch form of rnea_rows: POE_LANES rows per poe_rnea_lanes call,
 * which checks its inputs and results itself. It runs in the best build of
 * libpoe/rnea_lanes.c the CPU can run (poepy_isa: for AVX-512 or AVX2 + FMA
 * on x86-64, poe_lanes_avx512.c and poe_lanes_avx2.c; else the core's own,
 * SSE2 on x86-64), shared with a helper thread when large (rnea_batch). A
 * failing pass (a non-finite input or result) is redone by rnea_rows from
 * its first row on, so that the failure code is rnea_rows' own: the first
 * bad row. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(POEPY_NO_AVX2)
#define POEPY_X86 1 /* as poe_lanes_avx2.c and poe_lanes_avx512.c */
#endif
typedef poe_status (*poepy_lanes_fn)(const poe_model *, poe_lanes_data *, int, const double *,
                                     const double *, const double *, double *);
#if POEPY_X86
poe_status poepy_rnea_lanes_avx2(const poe_model *m, poe_lanes_data *d, int count,
                                 const double *q, const double *qd, const double *qdd,
                                 double *tau);
poe_status poepy_rnea_lanes_avx512(const poe_model *m, poe_lanes_data *d, int count,
                                   const double *q, const double *qd, const double *qdd,
                                   double *tau);
#endif

/* The builds of poe_rnea_lanes: 0 the core's (baseline flags), 1 AVX2 +
 * FMA, 2 AVX-512 (F, VL, DQ); batches run the best the CPU has, up to the
 * cap of poepy_set_batch_isa (for tests and benchmarks; -1: poe_rnea row by
 * row, as before poe_rnea_lanes). */
static int poepy_isa_cap = 2;

static int poepy_isa(void)
{
    int isa = 0;
#if POEPY_X86
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
        isa = 1;
        if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
            __builtin_cpu_supports("avx512dq"))
            isa = 2;
    }
#endif
    return isa < poepy_isa_cap ? isa : poepy_isa_cap;
}

static poepy_lanes_fn poepy_lanes_kernel(void)
{
    switch (poepy_isa()) {
#if POEPY_X86
    case 2: return poepy_rnea_lanes_avx512;
    case 1: return poepy_rnea_lanes_avx2;
#endif
    default: return poe_rnea_lanes;
    }
}

/* Caps the build (-1..2 as poepy_isa_cap); returns the one batches now run. */
int poepy_set_batch_isa(int cap)
{
    poepy_isa_cap = cap < -1 ? -1 : cap > 2 ? 2 : cap;
    return poepy_isa();
}

/* The name of the build batches run now, for reports. */
const char *poepy_batch_kernel(void)
{
    static const char *const name[4] = {"row by row (poe_rnea)", "baseline (the core's flags)",
                                        "AVX2 + FMA", "AVX-512"};
    return name[poepy_isa() + 1];
}

/* The CPUs this process may run on (1 if unknown). */
static int poepy_cpus(void)
{
#ifdef CPU_COUNT
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0)
        return CPU_COUNT(&set);
#endif
    return 1;
}

/* A batch of rnea_batch, and how far its rows are taken. */
typedef struct poepy_share {
    poepy_lanes_fn f;
    const poe_model *m;
    int n, N;
    const double *q, *qd, *qdd;
    double *tau;
    int next;   /* the first row not claimed yet */
    int failed; /* the first row of the first failing pass found, or N */
} poepy_share;

/* Rows [r0, r1) of s in passes of POE_LANES; the first row of the first
 * failing pass, or -1. */
static int poepy_run(const poepy_share *s, poe_lanes_data *ld, int r0, int r1)
{
    int r;
    for (r = r0; r < r1; r += POE_LANES) {
        const int c = r1 - r < POE_LANES ? r1 - r : POE_LANES;
        const size_t o = (size_t)r * s->n;
        if (s->f(s->m, ld, c, s->q + o, s->qd + o, s->qdd + o, s->tau + o) != POE_OK)
            return r;
    }
    return -1;
}

/* A batch of POEPY_SHARE_ROWS rows or more is shared with a helper thread:
 * one per process, started at the first such batch, waiting for work the
 * rest of the time. The batch is offered in chunks of POEPY_CHUNK rows that
 * either thread claims under poepy_pool.mu, each with its own scratch; the
 * caller takes chunks until none are left, withdraws the offer, and waits
 * only for a chunk the helper is running. So a helper that gets no CPU (a
 * busy machine) costs nothing but a wake-up: the caller does the work. One
 * batch is on offer at a time (others run on their own thread), and
 * poepy_set_threads(1) keeps every batch on its caller's thread. */
#define POEPY_SHARE_ROWS 512
#define POEPY_CHUNK 128

static struct {
    pthread_mutex_t mu;
    pthread_cond_t wake, idle;
    poepy_share *offer;   /* the batch on offer, or NULL */
    poepy_share *running; /* the batch the helper runs a chunk of, or NULL */
    int state;          /* 0: no helper yet; 1: running; -1: could not start one */
    poe_lanes_data *scratch;
} poepy_pool = {PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER, PTHREAD_COND_INITIALIZER,
                NULL, NULL, 0, NULL};

static int poepy_threads = 2; /* 1: no helper (poepy_set_threads) */

/* 1: batches on their caller's thread only; 2 (the default): shared with the
 * helper when the process may use two CPUs. Returns the setting. */
int poepy_set_threads(int threads)
{
    poepy_threads = threads < 2 ? 1 : 2;
    return poepy_threads;
}

/* Under poepy_pool.mu: rows [r0, r1) of s to run, or 0 if none are left. */
static int poepy_claim(poepy_share *s, int *r0, int *r1)
{
    if (s->next >= s->N || s->failed < s->N)
        return 0;
    *r0 = s->next;
    *r1 = s->N - s->next < POEPY_CHUNK ? s->N : s->next + POEPY_CHUNK;
    s->next = *r1;
    return 1;
}

static void *poepy_helper(void *arg)
{
    (void)arg;
    pthread_mutex_lock(&poepy_pool.mu);
    for (;;) {
        poepy_share *s;
        int r0, r1, bad;
        while (!poepy_pool.offer || !poepy_claim(poepy_pool.offer, &r0, &r1))
            pthread_cond_wait(&poepy_pool.wake, &poepy_pool.mu);
        s = poepy_pool.running = poepy_pool.offer;
        pthread_mutex_unlock(&poepy_pool.mu);
        bad = poepy_run(s, poepy_pool.scratch, r0, r1);
        pthread_mutex_lock(&poepy_pool.mu);
        if (bad >= 0 && bad < s->failed)
            s->failed = bad;
        poepy_pool.running = NULL;
        /* every caller waiting: one waits for this batch, others may have
         * waited through it (a chunk of an earlier batch) */
        pthread_cond_broadcast(&poepy_pool.idle);
    }
    return NULL;
}

/* fork() copies this thread only: the child starts without a helper. */
static void poepy_fork_prepare(void) { pthread_mutex_lock(&poepy_pool.mu); }
static void poepy_fork_parent(void) { pthread_mutex_unlock(&poepy_pool.mu); }
static void poepy_fork_child(void)
{
    poepy_pool.offer = NULL;
    poepy_pool.running = NULL;
    poepy_pool.state = 0;
    pthread_mutex_unlock(&poepy_pool.mu);
}

/* Under poepy_pool.mu: 1 if the helper runs (starting it if need be). */
static int poepy_helper_ready(void)
{
    pthread_attr_t attr;
    pthread_t t;
    if (poepy_pool.state == 0) {
        poepy_pool.state = -1;
        if (!poepy_pool.scratch)
            poepy_pool.scratch = (poe_lanes_data *)malloc(sizeof(poe_lanes_data));
        if (poepy_pool.scratch && pthread_attr_init(&attr) == 0) {
            static int atfork;
            if (!atfork)
                atfork = pthread_atfork(poepy_fork_prepare, poepy_fork_parent,
                                        poepy_fork_child) == 0;
            sigset_t all, old; /* signals stay with the interpreter's threads */
            sigfillset(&all);
            pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
            pthread_sigmask(SIG_SETMASK, &all, &old);
            if (atfork && pthread_create(&t, &attr, poepy_helper, NULL) == 0)
                poepy_pool.state = 1;
            pthread_sigmask(SIG_SETMASK, &old, NULL);
            pthread_attr_destroy(&attr);
        }
    }
    return poepy_pool.state == 1;
}

static long long rnea_batch(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                            const double *q, const double *qd, const double *qdd, double *tau)
{
    poepy_share s;
    int r0, r1, bad, shared = 0;
    if (poepy_isa_cap < 0 || (!l->lanes && !(l->lanes = malloc(sizeof *l->lanes))))
        return rnea_rows(m, d, 0, N, q, qd, qdd, tau);
    s.f = poepy_lanes_kernel();
    s.m = m;
    s.n = m->n;
    s.N = N;
    s.q = q, s.qd = qd, s.qdd = qdd, s.tau = tau;
    s.next = 0;
    s.failed = N;
    if (N >= POEPY_SHARE_ROWS && poepy_threads > 1 && poepy_cpus() > 1) {
        pthread_mutex_lock(&poepy_pool.mu);
        if (!poepy_pool.offer && poepy_helper_ready()) {
            poepy_pool.offer = &s;
            shared = 1;
            pthread_cond_signal(&poepy_pool.wake);
        }
        pthread_mutex_unlock(&poepy_pool.mu);
    }
    if (!shared) {
        bad = poepy_run(&s, l->lanes, 0, N);
        s.failed = bad < 0 ? N : bad;
    } else {
        for (;;) {
            pthread_mutex_lock(&poepy_pool.mu);
            if (!poepy_claim(&s, &r0, &r1)) {
                poepy_pool.offer = NULL; /* the helper takes no more of s... */
                while (poepy_pool.running == &s) /* ...and finishes what it took */
                    pthread_cond_wait(&poepy_pool.idle, &poepy_pool.mu);
                pthread_mutex_unlock(&poepy_pool.mu);
                break;
            }
            pthread_mutex_unlock(&poepy_pool.mu);
            if ((bad = poepy_run(&s, l->lanes, r0, r1)) >= 0) {
                pthread_mutex_lock(&poepy_pool.mu);
                if (bad < s.failed)
                    s.failed = bad;
                pthread_mutex_unlock(&poepy_pool.mu);
            }
        }
    }
    return s.failed >= N ? 0 : rnea_rows(m, d, s.failed, N, q, qd, qdd, tau);
}

static long long gravity_rows(const poe_model *m, poe_data *d, int N, const double *q,
                              double *tau)
{
    const int n = m->n;
    long long e;
    int r;
    for (r = 0; r < N; ++r) {
        const size_t o = (size_t)r * n;
        poe_status st;
        if ((e = poepy_check_row(&q, 1, n, r)) != 0)
            return e;
        if ((st = poe_gravity_torque(m, d, q + o, tau + o)) != POE_OK)
            return POEPY_FAIL(st, r);
    }
    return 0;
}

static long long derivative_rows(const poe_model *m, poe_data *d, int N, const double *q,
                                 const double *qd, const double *qdd, double *dtau_dq,
                                 double *dtau_dqd, double *dtau_dqdd)
{
    const int n = m->n;
    const double *in[3];
    long long e;
    int r;
    in[0] = q; in[1] = qd; in[2] = qdd;
    for (r = 0; r < N; ++r) {
        const size_t o = (size_t)r * n, oo = (size_t)r * n * n;
        poe_status st;
        if ((e = poepy_check_row(in, 3, n, r)) != 0)
            return e;
        st = poe_rnea_derivatives(m, d, q + o, qd + o, qdd + o, dtau_dq + oo, dtau_dqd + oo,
                                  dtau_dqdd + oo);
        if (st != POE_OK)
            return POEPY_FAIL(st, r);
    }
    return 0;
}

static long long crba_rows(const poe_model *m, poe_data *d, int N, const double *q, double *M)
{
    const int n = m->n;
    long long e;
    int r;
    for (r = 0; r < N; ++r) {
        poe_status st;
        if ((e = poepy_check_row(&q, 1, n, r)) != 0)
            return e;
        if ((st = poe_crba(m, d, q + (size_t)r * n, M + (size_t)r * n * n)) != POE_OK)
            return POEPY_FAIL(st, r);
    }
    return 0;
}

static long long aba_rows(const poe_model *m, poe_data *d, int N, const double *q,
                          const double *qd, const double *tau, double *qdd)
{
    const int n = m->n;
    const double *in[3];
    long long e;
    int r;
    in[0] = q; in[1] = qd; in[2] = tau;
    for (r = 0; r < N; ++r) {
        const size_t o = (size_t)r * n;
        poe_status st;
        if ((e = poepy_check_row(in, 3, n, r)) != 0)
            return e;
        if ((st = poe_aba(m, d, q + o, qd + o, tau + o, qdd + o)) != POE_OK)
            return POEPY_FAIL(st, r);
    }
    return 0;
}

/* Pose of a frame fixed on link `link` (-1: the base) at `offset` in that
 * link's frame: H = T_{0,link}(q) offset, 4x4 row-major per row of q. */
static long long pose_rows(const poe_model *m, poe_data *d, int N, const double *q, int link,
                           const poe_transform *offset, double *H)
{
    const int n = m->n;
    long long e;
    int r;
    for (r = 0; r < N; ++r) {
        poe_transform T;
        poe_status st;
        if ((e = poepy_check_row(&q, 1, n, r)) != 0)
            return e;
        if (link < 0) {
            T = *offset;
        } else {
            if ((st = poe_forward_kinematics(m, d, q + (size_t)r * n)) != POE_OK)
                return POEPY_FAIL(st, r);
            if ((st = poe_se3_mul(&d->X[link], offset, &T)) != POE_OK)
                return POEPY_FAIL(st, r);
        }
        if ((st = poe_transform_to_matrix(&T, H + (size_t)r * 16)) != POE_OK)
            return POEPY_FAIL(st, r);
    }
    return 0;
}

/* Jacobian (6 x n, rows (w, v)) of the point `point` (in the frame at
 * `offset` on link `link`; NULL = that frame's origin). POE_FRAME_BODY is
 * expressed in the axes of that frame, not of the link carrying it. A frame
 * on the base (link -1) does not move: J = 0. */
static long long jacobian_rows(const poe_model *m, poe_data *d, int N, const double *q,
                               int link, const poe_transform *offset, const double *point,
                               int frame, double *J)
{
    const int n = m->n;
    double p[3];
    long long e;
    int r, i, j, k;
    for (k = 0; k < 3; ++k) {
        p[k] = offset->p[k];
        if (point)
            for (j = 0; j < 3; ++j)
                p[k] += offset->R[k][j] * point[j];
    }
    for (r = 0; r < N; ++r) {
        double *Jr = J + (size_t)r * 6 * n;
        poe_status st;
        if ((e = poepy_check_row(&q, 1, n, r)) != 0)
            return e;
        if (link < 0) {
            memset(Jr, 0, sizeof(double) * 6 * (size_t)n);
            continue;
        }
        st = poe_jacobian(m, d, q + (size_t)r * n, link, p, (poe_frame)frame, Jr);
        if (st != POE_OK)
            return POEPY_FAIL(st, r);
        if (frame == POE_FRAME_BODY) {
            /* from the link's axes to the frame's: both halves times R^T */
            for (j = 0; j < n; ++j)
                for (k = 0; k < 6; k += 3) {
                    double c[3];
                    for (i = 0; i < 3; ++i)
                        c[i] = Jr[(k + i) * n + j];
                    for (i = 0; i < 3; ++i)
                        Jr[(k + i) * n + j] = offset->R[0][i] * c[0] + offset->R[1][i] * c[1] +
                                              offset->R[2][i] * c[2];
                }
        }
    }
    return 0;
}

/* The entry points: each loop under the Model's lock. */
#define POEPY_LOCKED(l, call)              \
    do {                                   \
        long long result_;                 \
        pthread_mutex_lock(&(l)->mutex);   \
        result_ = (call);                  \
        pthread_mutex_unlock(&(l)->mutex); \
        return result_;                    \
    } while (0)

long long poepy_rnea(poepy_lock *l, const poe_model *m, poe_data *d, int N, const double *q,
                     const double *qd, const double *qdd, double *tau)
{
    if (N < 2) /* one state (or none): the loop of poe_rnea */
        POEPY_LOCKED(l, rnea_rows(m, d, 0, N, q, qd, qdd, tau));
    POEPY_LOCKED(l, rnea_batch(l, m, d, N, q, qd, qdd, tau));
}

long long poepy_gravity_torque(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                               const double *q, double *tau)
{
    POEPY_LOCKED(l, gravity_rows(m, d, N, q, tau));
}

long long poepy_rnea_derivatives(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                                 const double *q, const double *qd, const double *qdd,
                                 double *dtau_dq, double *dtau_dqd, double *dtau_dqdd)
{
    POEPY_LOCKED(l, derivative_rows(m, d, N, q, qd, qdd, dtau_dq, dtau_dqd, dtau_dqdd));
}

long long poepy_crba(poepy_lock *l, const poe_model *m, poe_data *d, int N, const double *q,
                     double *M)
{
    POEPY_LOCKED(l, crba_rows(m, d, N, q, M));
}

long long poepy_aba(poepy_lock *l, const poe_model *m, poe_data *d, int N, const double *q,
                    const double *qd, const double *tau, double *qdd)
{
    POEPY_LOCKED(l, aba_rows(m, d, N, q, qd, tau, qdd));
}

long long poepy_frame_pose(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                           const double *q, int link, const poe_transform *offset, double *H)
{
    POEPY_LOCKED(l, pose_rows(m, d, N, q, link, offset, H));
}

long long poepy_jacobian(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                         const double *q, int link, const poe_transform *offset,
                         const double *point, int frame, double *J)
{
    POEPY_LOCKED(l, jacobian_rows(m, d, N, q, link, offset, point, frame, J));
}

/* q, qd, qdd, qddd (any NULL) of n curves at N times t in [0, T]: the spline
 * on its domain [u0, u1] played over [0, T]. */
poe_status poepy_spline_sample(const poe_bspline *b, const double *P, int n, double T, int N,
                               const double *t, double *q, double *qd, double *qdd,
                               double *qddd)
{
    double *out[4];
    poe_real u0, u1;
    poe_status st;
    int r, j, k;
    if ((st = poe_bspline_domain(b, &u0, &u1)) != POE_OK)
        return st;
    if (!(T > 0) || !isfinite(T))
        return POE_ERR_ARGUMENT;
    out[0] = q, out[1] = qd, out[2] = qdd, out[3] = qddd;
    for (r = 0; r < N; ++r) {
        const double L = u1 - u0, f = L / T;
        double *o[4];
        double scale = 1;
        for (k = 0; k < 4; ++k)
            o[k] = out[k] ? out[k] + (size_t)r * n : NULL;
        if (!isfinite(t[r]) || t[r] < 0 || t[r] > T)
            return isfinite(t[r]) ? POE_ERR_ARGUMENT : POE_ERR_NONFINITE;
        st = poe_bspline_eval(b, P, n, u0 + (t[r] / T > 1 ? 1 : t[r] / T) * L, o[0], o[1], o[2],
                              o[3]);
        if (st != POE_OK)
            return st;
        for (k = 1; k < 4; ++k) { /* d/dt = (L / T) d/du */
            scale *= f;
            if (o[k])
                for (j = 0; j < n; ++j)
                    o[k][j] *= scale;
        }
    }
    return POE_OK;
}

poe_status poepy_effort(poepy_lock *l, const poe_model *m, poe_data *d, const poe_bspline *b,
                        const double *P, double T, const poe_effort_config *cfg,
                        poe_effort_value *out, double *dJ_dP, double *dJp_dP)
{
    poe_status st;
    pthread_mutex_lock(&l->mutex);
    st = poe_effort(m, d, b, P, T, cfg, out, dJ_dP, dJp_dP);
    pthread_mutex_unlock(&l->mutex);
    return st;
}
"""

# The optimizer (libpoe/opt, poe/opt.h) joins the extension when Ipopt is
# there (pkg-config ipopt; Debian's coinor-libipopt-dev). Without it the
# package builds all the same, and poe.Problem.solve says what is missing.
OPT_CDEF = r"""
#define POE_MAX_CARTESIAN ...
typedef struct poe_cartesian {
    int link; poe_real point[3]; poe_transform target; int position_axes; int rotation_axes;
    int at_end;
} poe_cartesian;
typedef struct poe_opt_trajectory {
    int degree; int control_points; int free_start; int free_end;
    poe_real q_start[...]; poe_real q_end[...];
    const poe_real *initial;
    int locked[...];
    int rest_start; int rest_end; int start_velocity_set[...]; int end_velocity_set[...];
    poe_real start_velocity[...]; poe_real end_velocity[...];
    poe_real duration; poe_real duration_min; poe_real duration_max;
    ...;
} poe_opt_trajectory;
typedef struct poe_opt_cost {
    poe_real effort; poe_real weights[...]; int quadrature_points;
    poe_real terminal_weight[...]; poe_real terminal_target[...]; poe_real passive;
    poe_real payload;
    ...;
} poe_opt_cost;
typedef struct poe_opt_limits {
    int position; int velocity; int torque; int check_points;
    ...;
} poe_opt_limits;
typedef struct poe_opt_payload {
    int link; poe_inertia unit; poe_real mass; poe_real min; poe_real max;
    ...;
} poe_opt_payload;
typedef struct poe_opt_drives {
    int enabled; poe_real armature[...]; poe_real viscous[...]; poe_real coulomb[...];
    poe_real coulomb_speed;
    ...;
} poe_opt_drives;
#define POE_PATH_SPLINES ...
#define POE_PATH_INTEGRATED ...
#define POE_PATH_CLOSED_CHAIN ...
typedef struct poe_opt_integrated {
    int steps;
    ...;
} poe_opt_integrated;
typedef struct poe_closed_chain {
    int arm_a[3]; int arm_b[3]; poe_transform object; poe_transform grasp_b;
    poe_transform end_b; int elbow_a; int elbow_b; poe_real start[3]; poe_real goal[3];
    poe_real elbow_margin; int no_wrench;
} poe_closed_chain;
typedef struct poe_opt_problem {
    const poe_model *model;
    poe_opt_trajectory trajectory; poe_opt_cost cost; poe_opt_limits limits;
    int ncartesian; poe_cartesian cartesian[...];
    poe_opt_payload payload; poe_opt_drives drives;
    int path; poe_opt_integrated integrated; poe_closed_chain closed;
    ...;
} poe_opt_problem;
typedef struct poe_opt_options {
    double tol; int max_iter; double max_cpu_time; int print_level; int finite_differences;
    int derivative_test; int lbfgs_history; const char *ipopt;
    int (*progress)(void *user, int iter, double cost, double violation);
    void *user;
    int hessian;
} poe_opt_options;
#define POE_HESSIAN_AUTO ...
#define POE_HESSIAN_LIMITED_MEMORY ...
#define POE_HESSIAN_GAUSS_NEWTON ...
#define POE_HESSIAN_NEWTON ...
typedef struct poe_opt_result {
    int status; const char *status_name; double cost; double initial_cost; double effort;
    double initial_effort; double violation; int iterations; double solve_time;
    double duration; double payload; int hessian;
} poe_opt_result;
poe_status poe_opt_problem_defaults(poe_opt_problem *pb, const poe_model *m);
poe_status poe_opt_options_defaults(poe_opt_options *o);
int poe_opt_num_variables(const poe_opt_problem *pb);
poe_status poe_opt_check(const poe_opt_problem *pb, const char **why);
poe_status poe_opt_solve(const poe_opt_problem *pb, const poe_opt_options *o, poe_real *x,
                         poe_opt_result *res, const char **why);
poe_status poe_opt_decode(const poe_opt_problem *pb, const poe_real *x, poe_real *P,
                          poe_real *duration, poe_real *payload);
poe_status poe_opt_flight_samples(const poe_opt_problem *pb, const poe_real *x, int max,
                                  int *count, poe_real *t, poe_real *q, poe_real *qd,
                                  poe_real *qdd, poe_real *tau);
poe_status poe_opt_closed_samples(const poe_opt_problem *pb, const poe_real *x, int N,
                                  const poe_real *t, poe_real *q, poe_real *qd, poe_real *qdd,
                                  poe_real *tau, poe_real *wrench);
typedef struct poe_nlp poe_nlp;
poe_nlp *poe_nlp_create(const poe_opt_problem *pb, poe_status *st, const char **why);
void poe_nlp_destroy(poe_nlp *nlp);
int poe_nlp_num_variables(const poe_nlp *nlp);
poe_status poe_nlp_initial(const poe_nlp *nlp, double *x);
poe_status poe_nlp_effort(poe_nlp *nlp, const double *x, double *J);
extern "Python" int poepy_progress(void *user, int iter, double cost, double violation);
"""


def _ipopt_flags() -> dict | None:
    """Compiler and linker arguments of Ipopt from pkg-config, or None."""
    import shlex
    import subprocess
    try:
        cflags = subprocess.run(["pkg-config", "--cflags", "ipopt"], capture_output=True,
                                text=True, check=True).stdout
        libs = subprocess.run(["pkg-config", "--libs", "ipopt"], capture_output=True,
                              text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    out: dict = {"include_dirs": [], "extra_compile_args": [], "libraries": [],
                 "library_dirs": [], "extra_link_args": []}
    for f in shlex.split(cflags):
        (out["include_dirs"].append(f[2:]) if f.startswith("-I")
         else out["extra_compile_args"].append(f))
    for f in shlex.split(libs):
        if f.startswith("-l"):
            out["libraries"].append(f[2:])
        elif f.startswith("-L"):
            out["library_dirs"].append(f[2:])
        else:
            out["extra_link_args"].append(f)
    return out


_IPOPT = None if os.environ.get("POE_NO_IPOPT") else _ipopt_flags()

# POE_MAX_JOINTS=N in the environment of the build sizes the C structs for
# bigger models (the default of poe/config.h is 64).
_MAX_JOINTS = os.environ.get("POE_MAX_JOINTS", "").strip()
if _MAX_JOINTS and not _MAX_JOINTS.isdigit():
    raise RuntimeError(f"POE_MAX_JOINTS={_MAX_JOINTS!r} is not a number")

_sources = sorted(glob.glob(os.path.join(LIBPOE, "*.c")))
# libpoe/rnea_lanes.c twice more, for AVX2 + FMA and for AVX-512 (x86-64
# with gcc or clang; the glue picks the build the CPU runs), 8 states per
# pass in all three. POE_NO_AVX2=1 in the environment of the build leaves
# the two out.
_sources += [os.path.join(HERE, "poe_lanes_avx2.c"), os.path.join(HERE, "poe_lanes_avx512.c")]
_defines = [("POE_LANES", "8")]
if os.environ.get("POE_NO_AVX2"):
    _defines.append(("POEPY_NO_AVX2", "1"))
_ipopt = _IPOPT or {"include_dirs": [], "extra_compile_args": [], "libraries": [],
                    "library_dirs": [], "extra_link_args": []}
if _IPOPT:
    _sources += sorted(glob.glob(os.path.join(LIBPOE, "opt", "*.c")))

ffibuilder = FFI()
ffibuilder.cdef(CDEF + (OPT_CDEF if _IPOPT else ""))
ffibuilder.set_source(
    "poe._poe_cffi",
    ('#include "poe/opt.h"\n' if _IPOPT else "") + GLUE,
    sources=[_rel(p) for p in _sources],
    include_dirs=[_rel(INCLUDE), _rel(LIBPOE)] + _ipopt["include_dirs"],
    depends=[_rel(p) for p in sorted(glob.glob(os.path.join(INCLUDE, "poe", "*.h")))
             + [os.path.join(LIBPOE, "lie.h"), os.path.join(LIBPOE, "rnea_lanes.c")]],
    define_macros=([("POE_MAX_JOINTS", _MAX_JOINTS)] if _MAX_JOINTS else []) + _defines,
    extra_compile_args=["-O3"] + _ipopt["extra_compile_args"],  # -O3 as the Makefile's core
    libraries=["m", "pthread"] + _ipopt["libraries"],
    library_dirs=_ipopt["library_dirs"],
    extra_link_args=_ipopt["extra_link_args"],
)

if __name__ == "__main__":
    ffibuilder.compile(verbose=True)
