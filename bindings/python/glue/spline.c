/* Sampling a B-spline over [0, T], and the effort under the Model's lock. */
#include <math.h>
#include "poepy_internal.h"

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
    out[0] = q;
    out[1] = qd;
    out[2] = qdd;
    out[3] = qddd;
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
