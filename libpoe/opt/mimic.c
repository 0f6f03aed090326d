/* The independent joints' torques tau' = C^T tau of a tree with mimic
 * joints, and the weights C g of their curvature (mimic.h). A master is
 * never a mimic itself (poe_opt_check), so each mimic's row moves onto its
 * master's in any order. */
#include <math.h>
#include <string.h>
#include "mimic.h"
#include "nlp.h"

void poei_opt_mimic_rows_of(const poe_opt_mimic *mc, int columns, poe_real *D)
{
    int k, c;
    for (k = 0; k < mc->count; ++k) {
        poe_real *row = D + (size_t)mc->joint[k] * (size_t)columns;
        if (mc->master[k] >= 0) {
            poe_real *to = D + (size_t)mc->master[k] * (size_t)columns;
            for (c = 0; c < columns; ++c)
                to[c] += mc->multiplier[k] * row[c];
        }
        memset(row, 0, sizeof(poe_real) * (size_t)columns);
    }
}

void poei_opt_mimic_torque(const poe_opt_mimic *mc, poe_real *tau)
{
    poei_opt_mimic_rows_of(mc, 1, tau);
}

void poei_opt_mimic_weights(const poe_opt_mimic *mc, int n, const poe_real *g, poe_real *gt)
{
    int k;
    memcpy(gt, g, sizeof(poe_real) * (size_t)n);
    for (k = 0; k < mc->count; ++k)
        gt[mc->joint[k]] = mc->master[k] >= 0 ? mc->multiplier[k] * g[mc->master[k]] : 0;
}

/* A mimic's end (or its velocity there) against its master's: equal to
 * a q_master + b within rounding. */
static int follows(poe_real value, poe_real master, poe_real a, poe_real b)
{
    const poe_real want = a * master + b;
    return fabs((double)(value - want)) <= 1e-9 * (1 + fabs((double)want));
}

/* Mimic k's end configurations and velocities, where given, follow its
 * master's; a fixed end must (a free one is the initial guess). */
static int ends_follow(const poe_opt_problem *pb, int k)
{
    const poe_opt_trajectory *t = &pb->trajectory;
    const int j = pb->mimic.joint[k], i = pb->mimic.master[k];
    const poe_real a = pb->mimic.multiplier[k], b = pb->mimic.offset[k];
    const poe_real mq0 = i >= 0 ? t->q_start[i] : 0, mq1 = i >= 0 ? t->q_end[i] : 0;
    if ((!t->free_start && !follows(t->q_start[j], mq0, a, b)) ||
        (!t->free_end && !follows(t->q_end[j], mq1, a, b)))
        return 0;
    if (i < 0)
        return !t->start_velocity_set[j] && !t->end_velocity_set[j];
    return t->start_velocity_set[j] == t->start_velocity_set[i] &&
           t->end_velocity_set[j] == t->end_velocity_set[i] &&
           (!t->start_velocity_set[j] || follows(t->start_velocity[j], t->start_velocity[i], a, 0)) &&
           (!t->end_velocity_set[j] || follows(t->end_velocity[j], t->end_velocity[i], a, 0));
}

/* Mimic k on its own: its joint and master in range, distinct, finite. */
static poe_status check_one(const poe_opt_problem *pb, int k, const char **why)
{
    const poe_opt_mimic *mc = &pb->mimic;
    const int n = pb->model->n, j = mc->joint[k], i = mc->master[k];
    int l;
    if (j < 0 || j >= n || i < -1 || i >= n || i == j)
        return poei_opt_refuse(why, "a mimic's joint or master is not a joint of the model "
                                    "(or the same joint)", POE_ERR_ARGUMENT);
    if (!isfinite(mc->multiplier[k]) || !isfinite(mc->offset[k]))
        return poei_opt_refuse(why, "a mimic's multiplier or offset is not finite",
                               POE_ERR_NONFINITE);
    for (l = 0; l < mc->count; ++l)
        if ((l < k && mc->joint[l] == j) || mc->joint[l] == i)
            return poei_opt_refuse(why, "a joint mimics twice, or a master is a mimic itself",
                                   POE_ERR_ARGUMENT);
    if (pb->model->passive[j])
        return poei_opt_refuse(why, "a mimic joint is passive (its torque is its master's)",
                               POE_ERR_ARGUMENT);
    if ((i < 0 || pb->trajectory.locked[i]) && !pb->trajectory.locked[j])
        return poei_opt_refuse(why, "a mimic of a fixed or locked joint must be locked",
                               POE_ERR_ARGUMENT);
    if (!ends_follow(pb, k))
        return poei_opt_refuse(why, "a mimic's fixed end or boundary velocity does not follow "
                                    "its master's", POE_ERR_ARGUMENT);
    return POE_OK;
}

poe_status poei_opt_mimic_check(const poe_opt_problem *pb, const char **why)
{
    poe_status st = POE_OK;
    int k;
    if (pb->mimic.count == 0)
        return POE_OK;
    if (pb->mimic.count < 0 || pb->mimic.count > pb->model->n)
        return poei_opt_refuse(why, "mimic.count out of range", POE_ERR_SIZE);
    if (pb->path != POE_PATH_SPLINES || pb->loops.count > 0)
        return poei_opt_refuse(why, "mimic joints need every joint a B-spline and no loops",
                               POE_ERR_ARGUMENT);
    for (k = 0; k < pb->mimic.count && st == POE_OK; ++k)
        st = check_one(pb, k, why);
    return st;
}
