/* Validation of a model: the one gate for built and static models. */
#include "poe/inertia.h"
#include "internal.h"
#include "lie.h"

/* R orthonormal with det +1, to POEI_TOL_UNIT (internal.h). */
int poei_transform_is_rigid(const poe_transform *T)
{
    const poe_real(*R)[3] = T->R;
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            const poe_real d = R[0][i] * R[0][j] + R[1][i] * R[1][j] + R[2][i] * R[2][j];
            if (FABS(d - (poe_real)(i == j)) > POEI_TOL_UNIT)
                return 0;
        }
    return R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) -
               R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0]) +
               R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]) > 0;
}

/* (w, v) with |w| = 1 and w.v = 0 (revolute), or w = 0 and |v| = 1. */
static int is_unit_screw(const poe_real S[6])
{
    const poe_real ww = v3_dot(S, S), vv = v3_dot(S + 3, S + 3);
    if (ww == 0)
        return FABS(vv - 1) <= POEI_TOL_UNIT;
    return FABS(ww - 1) <= POEI_TOL_UNIT && FABS(v3_dot(S, S + 3)) <= POEI_TOL_UNIT * (1 + SQRT(vv));
}

static poe_status check_joint(const poe_model *m, int i)
{
    poe_status s;
    if (m->parent[i] < -1 || m->parent[i] >= i)
        return POE_ERR_PARENT;
    if (!poei_transform_finite(&m->M[i]) || !poei_all_finite(m->S[i], 6))
        return POE_ERR_NONFINITE;
    if (!poei_transform_is_rigid(&m->M[i]))
        return POE_ERR_TRANSFORM;
    if (!is_unit_screw(m->S[i]))
        return POE_ERR_AXIS;
    s = poe_inertia_check(&m->G[i]);
    if (s != POE_OK)
        return s;
    if (isnan(m->lower[i]) || isnan(m->upper[i]) || isnan(m->velocity[i]) ||
        isnan(m->effort[i]))
        return POE_ERR_NONFINITE;
    if (m->lower[i] > m->upper[i] || !(m->velocity[i] > 0) || !(m->effort[i] > 0) ||
        m->lower[i] == INFINITY || m->upper[i] == -INFINITY)
        return POE_ERR_LIMITS;
    if (m->passive[i] != 0 && m->passive[i] != 1)
        return POE_ERR_ARGUMENT;
    return POE_OK;
}

/* The status of the model and, through *where, the joint it concerns. */
static poe_status validate(const poe_model *m, int *where)
{
    int i;
    *where = -1;
    if (!m)
        return POE_ERR_NULL;
    if (m->n < 1 || m->n > POE_MAX_JOINTS)
        return POE_ERR_SIZE;
    if (!poei_all_finite(m->gravity, 3))
        return POE_ERR_NONFINITE;
    for (i = 0; i < m->n; ++i) {
        const poe_status s = check_joint(m, i);
        if (s != POE_OK) {
            *where = i;
            return s;
        }
    }
    return POE_OK;
}

poe_status poe_model_validate(const poe_model *m)
{
    int where;
    return validate(m, &where);
}

int poe_model_first_invalid_joint(const poe_model *m)
{
    int where;
    (void)validate(m, &where);
    return where;
}

int poe_joint_is_revolute(const poe_model *m, int i)
{
    return m && i >= 0 && i < m->n && v3_dot(m->S[i], m->S[i]) > 0;
}
