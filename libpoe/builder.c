/* Run-time model construction with fixed joints folded into their parents. */
#include "poe/builder.h"
#include "poe/inertia.h"
#include "internal.h"
#include "lie.h"

poe_status poe_builder_init(poe_builder *b, poe_model *model, const poe_real gravity[3])
{
    int k;
    if (!b || !model)
        return POE_ERR_NULL;
    if (gravity && !poei_all_finite(gravity, 3))
        return POE_ERR_NONFINITE;
    model->n = 0;
    for (k = 0; k < 3; ++k)
        model->gravity[k] = gravity ? gravity[k] : (k == 2 ? (poe_real)-9.81 : 0);
    b->model = model;
    b->nbodies = 1;
    b->link[0] = -1;
    b->joint[0] = -1;
    tf_identity(&b->offset[0]);
    return POE_OK;
}

static poe_status check_body(const poe_builder *b, int body)
{
    if (!b || !b->model)
        return POE_ERR_NULL;
    return body >= 0 && body < b->nbodies ? POE_OK : POE_ERR_SIZE;
}

/* A new link i hanging from link `up` at pose F (in up's frame). */
static poe_status add_link(poe_builder *b, int up, const poe_transform *F, poe_joint_type type,
                           const poe_real axis[3], const poe_inertia *G)
{
    poe_model *m = b->model;
    const int i = m->n;
    const poe_real nn = axis ? v3_dot(axis, axis) : 0;
    int k;
    if (!axis)
        return POE_ERR_NULL;
    if (!poei_all_finite(axis, 3))
        return POE_ERR_NONFINITE;
    if (FABS(nn - 1) > POEI_TOL_UNIT)
        return POE_ERR_AXIS;
    if (i >= POE_MAX_JOINTS)
        return POE_ERR_SIZE;
    m->parent[i] = up;
    m->M[i] = *F;
    for (k = 0; k < 3; ++k) {
        m->S[i][k] = type == POE_JOINT_REVOLUTE ? axis[k] : 0;
        m->S[i][k + 3] = type == POE_JOINT_PRISMATIC ? axis[k] : 0;
    }
    if (G) {
        m->G[i] = *G;
    } else {
        const poe_inertia z = {0, {0, 0, 0}, {0, 0, 0, 0, 0, 0}};
        m->G[i] = z;
    }
    m->lower[i] = -INFINITY;
    m->upper[i] = INFINITY;
    m->velocity[i] = INFINITY;
    m->effort[i] = INFINITY;
    m->passive[i] = 0;
    m->n = i + 1;
    return POE_OK;
}

poe_status poe_builder_add(poe_builder *b, int parent, poe_joint_type type,
                           const poe_transform *M, const poe_real axis[3],
                           const poe_inertia *G, int *body)
{
    poe_transform F;
    poe_status st;
    int up, nb;
    if ((st = check_body(b, parent)) != POE_OK)
        return st;
    if (!M)
        return POE_ERR_NULL;
    if (type != POE_JOINT_REVOLUTE && type != POE_JOINT_PRISMATIC && type != POE_JOINT_FIXED)
        return POE_ERR_ARGUMENT;
    if (b->nbodies >= POE_MAX_BODIES)
        return POE_ERR_SIZE;
    if (!poei_transform_finite(M))
        return POE_ERR_NONFINITE;
    if (!poei_transform_is_rigid(M))
        return POE_ERR_TRANSFORM;
    if (G && (st = poe_inertia_check(G)) != POE_OK)
        return st;
    up = b->link[parent];
    tf_mul(&b->offset[parent], M, &F); /* the new frame in the carrying link's frame */
    if (!poei_transform_finite(&F)) /* offsets far out, chained */
        return POE_ERR_NONFINITE;
    nb = b->nbodies;
    if (type == POE_JOINT_FIXED) {
        b->link[nb] = up;
        b->joint[nb] = -1;
        b->offset[nb] = F;
        if (G && up >= 0) {
            poe_inertia Gu;
            inertia_transform(&F, G, &Gu);
            inertia_add_to(&Gu, &b->model->G[up]);
        }
    } else {
        if ((st = add_link(b, up, &F, type, axis, G)) != POE_OK)
            return st;
        b->link[nb] = b->joint[nb] = b->model->n - 1;
        tf_identity(&b->offset[nb]);
    }
    b->nbodies = nb + 1;
    if (body)
        *body = nb;
    return POE_OK;
}

poe_status poe_builder_set_limits(poe_builder *b, int body, poe_real lower, poe_real upper,
                                  poe_real velocity, poe_real effort)
{
    poe_status st;
    int i;
    if ((st = check_body(b, body)) != POE_OK)
        return st;
    if ((i = b->joint[body]) < 0)
        return POE_ERR_ARGUMENT;
    if (isnan(lower) || isnan(upper) || isnan(velocity) || isnan(effort))
        return POE_ERR_NONFINITE;
    if (lower > upper || !(velocity > 0) || !(effort > 0))
        return POE_ERR_LIMITS;
    b->model->lower[i] = lower;
    b->model->upper[i] = upper;
    b->model->velocity[i] = velocity;
    b->model->effort[i] = effort;
    return POE_OK;
}

poe_status poe_builder_set_passive(poe_builder *b, int body, int passive)
{
    poe_status st;
    int i;
    if ((st = check_body(b, body)) != POE_OK)
        return st;
    if ((i = b->joint[body]) < 0 || (passive != 0 && passive != 1))
        return POE_ERR_ARGUMENT;
    b->model->passive[i] = passive;
    return POE_OK;
}

poe_status poe_builder_frame(const poe_builder *b, int body, int *link, poe_transform *T)
{
    poe_status st;
    if ((st = check_body(b, body)) != POE_OK)
        return st;
    if (!link || !T)
        return POE_ERR_NULL;
    *link = b->link[body];
    *T = b->offset[body];
    return POE_OK;
}

poe_status poe_builder_finish(const poe_builder *b)
{
    if (!b || !b->model)
        return POE_ERR_NULL;
    return poe_model_validate(b->model);
}
