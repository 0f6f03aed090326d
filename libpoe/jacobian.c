/* Jacobians of a point on a link, from the base-frame joint screws. */
#include "poe/kinematics.h"
#include "internal.h"
#include "lie.h"

poe_status poe_jacobian(const poe_model *m, poe_data *d, const poe_real *q, int link,
                        const poe_real point[3], poe_frame frame, poe_real *J)
{
    const int n = m ? m->n : 0;
    poe_real pw[3];
    poe_transform F;
    poe_status st;
    int j, r;
    if (!m || !d || !q || !J)
        return POE_ERR_NULL;
    if (frame != POE_FRAME_SPATIAL && frame != POE_FRAME_BODY && frame != POE_FRAME_WORLD)
        return POE_ERR_ARGUMENT;
    if ((st = poe_forward_kinematics(m, d, q)) != POE_OK)
        return st;
    if (link < 0 || link >= n)
        return POE_ERR_SIZE;
    if (point && !poei_all_finite(point, 3))
        return POE_ERR_NONFINITE;
    /* F = T_{0,i} Trans(point): the frame whose twist the body Jacobian gives */
    F = d->X[link];
    if (point) {
        rot(&d->X[link], point, pw);
        for (r = 0; r < 3; ++r)
            F.p[r] += pw[r];
    }
    for (r = 0; r < 3; ++r)
        pw[r] = F.p[r];
    for (j = 0; j < 6 * n; ++j)
        J[j] = 0;
    for (j = link; j >= 0; j = m->parent[j]) {
        poe_real col[6];
        const poe_real *s = d->s[j];
        if (frame == POE_FRAME_SPATIAL) {
            v6_copy(s, col);
        } else if (frame == POE_FRAME_BODY) {
            twist_Ad_inv(&F, s, col);
        } else { /* velocity of the point: v + w x p */
            v6_copy(s, col);
            v3_cross_add(s, pw, col + 3);
        }
        for (r = 0; r < 6; ++r)
            J[r * n + j] = col[r];
    }
    return poei_all_finite(J, 6 * n) ? POE_OK : POE_ERR_NONFINITE;
}
