/* A Model's lock, and the changes Python makes to a model under it. */
#include <stdlib.h>
#include "poepy_internal.h"

poepy_lock *poepy_lock_new(void)
{
    poepy_lock *l = malloc(sizeof *l);
    if (!l)
        return NULL;
    l->lanes = NULL;
    if (pthread_mutex_init(&l->mutex, NULL) != 0) {
        free(l);
        return NULL;
    }
    return l;
}

void poepy_lock_free(poepy_lock *l)
{
    if (!l)
        return;
    free(l->lanes);
    pthread_mutex_destroy(&l->mutex);
    free(l);
}

void poepy_set_gravity(poepy_lock *l, poe_model *m, const double g[3])
{
    pthread_mutex_lock(&l->mutex);
    m->gravity[0] = g[0];
    m->gravity[1] = g[1];
    m->gravity[2] = g[2];
    pthread_mutex_unlock(&l->mutex);
}

/* G_link + mass unit: RNEA is linear in the inertia, so a payload of fixed
 * shape adds its unit inertia scaled by its mass (as poe/opt.h models it). */
poe_status poepy_add_payload(poepy_lock *l, poe_model *m, int link, const poe_inertia *unit,
                             double mass)
{
    poe_inertia G;
    poe_status st;
    int k;
    if (!l || !m || !unit)
        return POE_ERR_NULL;
    if (link < 0 || link >= m->n)
        return POE_ERR_ARGUMENT;
    G.m = mass * unit->m;
    for (k = 0; k < 3; ++k)
        G.h[k] = mass * unit->h[k];
    for (k = 0; k < 6; ++k)
        G.I[k] = mass * unit->I[k];
    pthread_mutex_lock(&l->mutex);
    st = poe_inertia_add(&m->G[link], &G, &m->G[link]);
    pthread_mutex_unlock(&l->mutex);
    return st;
}
