/* golden.h - reads the reference files of tools/make_golden.py: a header
 * line, then records "key count v1 ... vcount". */
#ifndef POE_TESTS_GOLDEN_H
#define POE_TESTS_GOLDEN_H

#include <stdio.h>
#include <string.h>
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

#endif
