/* The batch form of inverse dynamics (poepy_rnea with N >= 2): POE_LANES
 * rows per poe_rnea_lanes call, which checks its inputs and results itself.
 * It runs in the best build of libpoe/rnea_lanes.c the CPU can run (for
 * AVX-512 or AVX2 + FMA on x86-64, lanes_avx512.c and lanes_avx2.c; else the
 * core's own, SSE2 on x86-64), shared with a helper thread when large. A
 * failing pass (a non-finite input or result) is redone row by row from its
 * first row on, so that the failure code is the row loop's own: the first
 * bad row. */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <stdlib.h>
#include "poepy_internal.h"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(POEPY_NO_AVX2)
#define POEPY_X86 1 /* as lanes_avx2.c and lanes_avx512.c */
#endif
typedef poe_status (*lanes_fn)(const poe_model *, poe_lanes_data *, int, const double *,
                               const double *, const double *, double *);
#if POEPY_X86
poe_status poepy_rnea_lanes_avx2(const poe_model *m, poe_lanes_data *d, int count,
                                 const double *q, const double *qd, const double *qdd,
                                 double *tau);
poe_status poepy_rnea_lanes_avx512(const poe_model *m, poe_lanes_data *d, int count,
                                   const double *q, const double *qd, const double *qdd,
                                   double *tau);
#endif

/* The cap of poepy_set_batch_isa. */
static int isa_cap = 2;

/* The best build the CPU runs, up to the cap. */
static int isa(void)
{
    int best = 0;
#if POEPY_X86
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
        best = 1;
        if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
            __builtin_cpu_supports("avx512dq"))
            best = 2;
    }
#endif
    return best < isa_cap ? best : isa_cap;
}

static lanes_fn lanes_kernel(void)
{
    switch (isa()) {
#if POEPY_X86
    case 2: return poepy_rnea_lanes_avx512;
    case 1: return poepy_rnea_lanes_avx2;
#endif
    default: return poe_rnea_lanes;
    }
}

int poepy_set_batch_isa(int cap)
{
    isa_cap = cap < -1 ? -1 : cap > 2 ? 2 : cap;
    return isa();
}

const char *poepy_batch_kernel(void)
{
    static const char *const name[4] = {"row by row (poe_rnea)", "baseline (the core's flags)",
                                        "AVX2 + FMA", "AVX-512"};
    return name[isa() + 1];
}

/* The CPUs this process may run on (1 if unknown). */
static int cpus(void)
{
#ifdef CPU_COUNT
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0)
        return CPU_COUNT(&set);
#endif
    return 1;
}

/* A batch, and how far its rows are taken. */
typedef struct share {
    lanes_fn f;
    const poe_model *m;
    int n, N;
    const double *q, *qd, *qdd;
    double *tau;
    int next;   /* the first row not claimed yet */
    int failed; /* the first row of the first failing pass found, or N */
} share;

/* Rows [r0, r1) of s in passes of POE_LANES; the first row of the first
 * failing pass, or -1. */
static int run(const share *s, poe_lanes_data *ld, int r0, int r1)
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
 * rest of the time. The batch is offered in chunks of CHUNK rows that
 * either thread claims under pool.mu, each with its own scratch; the caller
 * takes chunks until none are left, withdraws the offer, and waits only for
 * a chunk the helper is running. So a helper that gets no CPU (a busy
 * machine) costs nothing but a wake-up: the caller does the work. One batch
 * is on offer at a time (others run on their own thread), and
 * poepy_set_threads(1) keeps every batch on its caller's thread. */
#define CHUNK 128

static struct {
    pthread_mutex_t mu;
    pthread_cond_t wake, idle;
    share *offer;   /* the batch on offer, or NULL */
    share *running; /* the batch the helper runs a chunk of, or NULL */
    int state;      /* 0: no helper yet; 1: running; -1: could not start one */
    poe_lanes_data *scratch;
} pool = {PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER, PTHREAD_COND_INITIALIZER,
          NULL, NULL, 0, NULL};

static int threads = 2; /* 1: no helper (poepy_set_threads) */

int poepy_set_threads(int t)
{
    threads = t < 2 ? 1 : 2;
    return threads;
}

/* Under pool.mu: rows [r0, r1) of s to run, or 0 if none are left. */
static int claim(share *s, int *r0, int *r1)
{
    if (s->next >= s->N || s->failed < s->N)
        return 0;
    *r0 = s->next;
    *r1 = s->N - s->next < CHUNK ? s->N : s->next + CHUNK;
    s->next = *r1;
    return 1;
}

/* Under pool.mu: s->failed lowered to the failing pass `bad` (-1: none). */
static void note_failure(share *s, int bad)
{
    if (bad >= 0 && bad < s->failed)
        s->failed = bad;
}

static void *helper(void *arg)
{
    (void)arg;
    pthread_mutex_lock(&pool.mu);
    for (;;) {
        share *s;
        int r0, r1, bad;
        while (!pool.offer || !claim(pool.offer, &r0, &r1))
            pthread_cond_wait(&pool.wake, &pool.mu);
        s = pool.running = pool.offer;
        pthread_mutex_unlock(&pool.mu);
        bad = run(s, pool.scratch, r0, r1);
        pthread_mutex_lock(&pool.mu);
        note_failure(s, bad);
        pool.running = NULL;
        /* every caller waiting: one waits for this batch, others may have
         * waited through it (a chunk of an earlier batch) */
        pthread_cond_broadcast(&pool.idle);
    }
    return NULL;
}

/* fork() copies this thread only: the child starts without a helper. */
static void fork_prepare(void) { pthread_mutex_lock(&pool.mu); }
static void fork_parent(void) { pthread_mutex_unlock(&pool.mu); }
static void fork_child(void)
{
    pool.offer = NULL;
    pool.running = NULL;
    pool.state = 0;
    pthread_mutex_unlock(&pool.mu);
}

/* Starts the helper thread with every signal blocked (signals stay with
 * the interpreter's threads); 1 on success. */
static int start_helper(void)
{
    static int atfork;
    pthread_attr_t attr;
    pthread_t t;
    sigset_t all, old;
    int ok = 0;
    if (!atfork)
        atfork = pthread_atfork(fork_prepare, fork_parent, fork_child) == 0;
    if (!atfork || pthread_attr_init(&attr) != 0)
        return 0;
    sigfillset(&all);
    pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
    pthread_sigmask(SIG_SETMASK, &all, &old);
    ok = pthread_create(&t, &attr, helper, NULL) == 0;
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    pthread_attr_destroy(&attr);
    return ok;
}

/* Under pool.mu: 1 if the helper runs (starting it if need be). */
static int helper_ready(void)
{
    if (pool.state == 0) {
        pool.state = -1;
        if (!pool.scratch)
            pool.scratch = malloc(sizeof *pool.scratch);
        if (pool.scratch && start_helper())
            pool.state = 1;
    }
    return pool.state == 1;
}

/* Offers s to the helper if it is large and one may run; 1 if offered. */
static int offer(share *s)
{
    int shared = 0;
    if (s->N < POEPY_SHARE_ROWS || threads < 2 || cpus() < 2)
        return 0;
    pthread_mutex_lock(&pool.mu);
    if (!pool.offer && helper_ready()) {
        pool.offer = s;
        shared = 1;
        pthread_cond_signal(&pool.wake);
    }
    pthread_mutex_unlock(&pool.mu);
    return shared;
}

/* The caller's share of an offered batch: chunks until none are left, then
 * the offer withdrawn and the helper's last chunk of s waited for. */
static void run_shared(share *s, poe_lanes_data *ld)
{
    int r0, r1, bad;
    for (;;) {
        pthread_mutex_lock(&pool.mu);
        if (!claim(s, &r0, &r1)) {
            pool.offer = NULL;        /* the helper takes no more of s... */
            while (pool.running == s) /* ...and finishes what it took */
                pthread_cond_wait(&pool.idle, &pool.mu);
            pthread_mutex_unlock(&pool.mu);
            return;
        }
        pthread_mutex_unlock(&pool.mu);
        if ((bad = run(s, ld, r0, r1)) >= 0) {
            pthread_mutex_lock(&pool.mu);
            note_failure(s, bad);
            pthread_mutex_unlock(&pool.mu);
        }
    }
}

long long glue_rnea_batch(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                          const double *q, const double *qd, const double *qdd, double *tau)
{
    share s;
    if (isa_cap < 0 || (!l->lanes && !(l->lanes = malloc(sizeof *l->lanes))))
        return glue_rnea_rows(m, d, 0, N, q, qd, qdd, tau);
    s.f = lanes_kernel();
    s.m = m;
    s.n = m->n;
    s.N = N;
    s.q = q;
    s.qd = qd;
    s.qdd = qdd;
    s.tau = tau;
    s.next = 0;
    s.failed = N;
    if (offer(&s)) {
        run_shared(&s, l->lanes);
    } else {
        const int bad = run(&s, l->lanes, 0, N);
        s.failed = bad < 0 ? N : bad;
    }
    return s.failed >= N ? 0 : glue_rnea_rows(m, d, s.failed, N, q, qd, qdd, tau);
}
