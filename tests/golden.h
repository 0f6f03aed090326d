/* golden.h - reads the reference files of tools/make_golden.py: a header
 * line, then records "key count v1 ... vcount". */
#ifndef POE_TESTS_GOLDEN_H
#define POE_TESTS_GOLDEN_H

#include <stdio.h>
#include <string.h>
#include "check.h"
#include "poe/poe.h"

#define GOLDEN_MAX 8192

typedef struct golden_record {
    char key[64];
    int count;
    double v[GOLDEN_MAX];
} golden_record;

/* Reads the next record into r; it must be named `key`. 1 on success. */
static inline int golden_read(FILE *f, const char *key, golden_record *r)
{
    int k;
    if (fscanf(f, "%63s %d", r->key, &r->count) != 2 || strcmp(r->key, key) != 0 ||
        r->count < 0 || r->count > GOLDEN_MAX) {
        fprintf(stderr, "golden: expected record %s, got %s\n", key, r->key);
        return 0;
    }
    for (k = 0; k < r->count; ++k)
        if (fscanf(f, "%lf", &r->v[k]) != 1)
            return 0;
    return 1;
}

/* Opens a golden file and loads its model; NULL on error. */
static inline FILE *golden_open_model(const char *path, poe_model *m, golden_record *r)
{
    char line[512];
    FILE *f = fopen(path, "r");
    int i, k, n;
    if (!f || !fgets(line, sizeof line, f) || strncmp(line, "poe-golden 1", 12) != 0) {
        fprintf(stderr, "golden: cannot read %s\n", path);
        if (f)
            fclose(f);
        return NULL;
    }
    memset(m, 0, sizeof *m);
    if (!golden_read(f, "n", r))
        goto fail;
    n = m->n = (int)r->v[0];
    if (n < 1 || n > POE_MAX_JOINTS || !golden_read(f, "gravity", r))
        goto fail;
    for (k = 0; k < 3; ++k)
        m->gravity[k] = (poe_real)r->v[k];
    if (!golden_read(f, "parent", r))
        goto fail;
    for (i = 0; i < n; ++i) {
        m->parent[i] = (int)r->v[i];
        m->lower[i] = -INFINITY;
        m->upper[i] = m->velocity[i] = m->effort[i] = INFINITY;
    }
    if (!golden_read(f, "M", r))
        goto fail;
    for (i = 0; i < n; ++i)
        for (k = 0; k < 3; ++k) {
            m->M[i].R[k][0] = (poe_real)r->v[12 * i + 3 * k];
            m->M[i].R[k][1] = (poe_real)r->v[12 * i + 3 * k + 1];
            m->M[i].R[k][2] = (poe_real)r->v[12 * i + 3 * k + 2];
            m->M[i].p[k] = (poe_real)r->v[12 * i + 9 + k];
        }
    if (!golden_read(f, "S", r))
        goto fail;
    for (i = 0; i < n; ++i)
        for (k = 0; k < 6; ++k)
            m->S[i][k] = (poe_real)r->v[6 * i + k];
    if (!golden_read(f, "inertia", r))
        goto fail;
    for (i = 0; i < n; ++i) {
        m->G[i].m = (poe_real)r->v[10 * i];
        for (k = 0; k < 3; ++k)
            m->G[i].h[k] = (poe_real)r->v[10 * i + 1 + k];
        for (k = 0; k < 6; ++k)
            m->G[i].I[k] = (poe_real)r->v[10 * i + 4 + k];
    }
    return f;
fail:
    fclose(f);
    return NULL;
}

static inline void golden_to_real(const golden_record *r, poe_real *x)
{
    int k;
    for (k = 0; k < r->count; ++k)
        x[k] = (poe_real)r->v[k];
}

/* The records of one state, in the order of the file. */
typedef struct golden_state {
    golden_record q, qd, qdd, tau, dtau_dq, dtau_dqd, mass, aba_tau, aba_qdd, aba_dqdd_dq,
        aba_dqdd_dqd, aba_minv, poses, jacobian_link, jac[3]; /* jac: spatial, body, world */
} golden_state;

/* Reads the next state into s; 1 on success. */
static inline int golden_read_state(FILE *f, golden_state *s)
{
    return golden_read(f, "q", &s->q) && golden_read(f, "qd", &s->qd) &&
           golden_read(f, "qdd", &s->qdd) && golden_read(f, "tau", &s->tau) &&
           golden_read(f, "dtau_dq", &s->dtau_dq) && golden_read(f, "dtau_dqd", &s->dtau_dqd) &&
           golden_read(f, "mass", &s->mass) && golden_read(f, "aba_tau", &s->aba_tau) &&
           golden_read(f, "aba_qdd", &s->aba_qdd) &&
           golden_read(f, "aba_dqdd_dq", &s->aba_dqdd_dq) &&
           golden_read(f, "aba_dqdd_dqd", &s->aba_dqdd_dqd) &&
           golden_read(f, "aba_minv", &s->aba_minv) && golden_read(f, "poses", &s->poses) &&
           golden_read(f, "jacobian_link", &s->jacobian_link) &&
           golden_read(f, "jac_spatial", &s->jac[0]) && golden_read(f, "jac_body", &s->jac[1]) &&
           golden_read(f, "jac_world", &s->jac[2]);
}

/* ours against the golden record r of the model `name`, to TOL_GOLDEN. */
static inline void golden_compare(const char *name, const golden_record *r, const poe_real *ours)
{
    char what[128];
    snprintf(what, sizeof what, "%s %s", name, r->key);
    check_near(what, ours, r->v, r->count, TOL_GOLDEN);
}

/* Every state of the golden files in dir (planar5r, ur5, tree17) through
 * check, after each model loads and validates. */
static inline void golden_check_all(const char *dir,
                                    void (*check)(const char *name, const poe_model *m,
                                                  const golden_state *s))
{
    static const char *const names[] = {"planar5r", "ur5", "tree17"};
    static poe_model m;
    static golden_state s; /* large: keep off the stack */
    static golden_record r;
    char path[512];
    int i, k, states;
    for (i = 0; i < 3; ++i) {
        FILE *f;
        snprintf(path, sizeof path, "%s/%s.txt", dir, names[i]);
        f = golden_open_model(path, &m, &r);
        check_true(f != NULL, "%s: cannot load", path);
        if (!f)
            continue;
        check_status(poe_model_validate(&m), POE_OK, names[i]);
        states = golden_read(f, "states", &r) ? (int)r.v[0] : 0;
        for (k = 0; k < states; ++k) {
            if (!golden_read_state(f, &s)) {
                check_true(0, "%s: state %d unreadable", path, k);
                break;
            }
            check(names[i], &m, &s);
        }
        fclose(f);
    }
}

#endif
