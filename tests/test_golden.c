/* poe against Pinocchio: the golden files of tools/make_golden.py. */
#include <stdlib.h>
#include "check.h"
#include "golden.h"

static golden_record rec; /* large: keep off the stack */
static poe_data data;

static void compare(FILE *f, const char *key, const poe_real *ours, const char *model)
{
    char what[128];
    if (!golden_read(f, key, &rec)) {
        check_true(0, "%s: golden record %s unreadable", model, key);
        return;
    }
    snprintf(what, sizeof what, "%s %s", model, key);
    check_near(what, ours, rec.v, rec.count, TOL_GOLDEN);
}

static void read_into(FILE *f, const char *key, poe_real *x)
{
    if (golden_read(f, key, &rec))
        golden_to_real(&rec, x);
}

static void run(const char *dir, const char *name)
{
    static poe_real q[POE_MAX_JOINTS], qd[POE_MAX_JOINTS], qdd[POE_MAX_JOINTS];
    static poe_real tau[POE_MAX_JOINTS], out[POE_MAX_JOINTS], poses[POE_MAX_JOINTS * 12];
    static poe_real dq[POE_MAX_JOINTS * POE_MAX_JOINTS], dqd[POE_MAX_JOINTS * POE_MAX_JOINTS];
    static poe_real M[POE_MAX_JOINTS * POE_MAX_JOINTS], J[6 * POE_MAX_JOINTS];
    static poe_model m;
    char path[512];
    FILE *f;
    int s, states, i, k, n, link;
    const poe_frame frames[3] = {POE_FRAME_SPATIAL, POE_FRAME_BODY, POE_FRAME_WORLD};
    const char *jkeys[3] = {"jac_spatial", "jac_body", "jac_world"};

    snprintf(path, sizeof path, "%s/%s.txt", dir, name);
    f = golden_open_model(path, &m, &rec);
    check_true(f != NULL, "%s: cannot load", path);
    if (!f)
        return;
    n = m.n;
    check_status(poe_model_validate(&m), POE_OK, name);
    if (!golden_read(f, "states", &rec))
        goto done;
    states = (int)rec.v[0];
    for (s = 0; s < states; ++s) {
        read_into(f, "q", q);
        read_into(f, "qd", qd);
        read_into(f, "qdd", qdd);
        check_status(poe_rnea(&m, &data, q, qd, qdd, out), POE_OK, "rnea");
        compare(f, "tau", out, name);
        check_status(poe_rnea_derivatives(&m, &data, q, qd, qdd, dq, dqd, M), POE_OK,
                     "rnea_derivatives");
        compare(f, "dtau_dq", dq, name);
        compare(f, "dtau_dqd", dqd, name);
        if (!golden_read(f, "mass", &rec))
            break;
        check_near("rnea_derivatives dtau/dqdd vs mass", M, rec.v, n * n, TOL_GOLDEN);
        check_status(poe_crba(&m, &data, q, M), POE_OK, "crba");
        check_near("crba vs mass", M, rec.v, n * n, TOL_GOLDEN);
        read_into(f, "aba_tau", tau);
        check_status(poe_aba(&m, &data, q, qd, tau, out), POE_OK, "aba");
        compare(f, "aba_qdd", out, name);
        check_status(poe_forward_kinematics(&m, &data, q), POE_OK, "fk");
        for (i = 0; i < n; ++i)
            for (k = 0; k < 3; ++k) {
                poses[12 * i + 3 * k] = data.X[i].R[k][0];
                poses[12 * i + 3 * k + 1] = data.X[i].R[k][1];
                poses[12 * i + 3 * k + 2] = data.X[i].R[k][2];
                poses[12 * i + 9 + k] = data.X[i].p[k];
            }
        compare(f, "poses", poses, name);
        if (!golden_read(f, "jacobian_link", &rec))
            break;
        link = (int)rec.v[0];
        for (k = 0; k < 3; ++k) {
            check_status(poe_jacobian(&m, &data, q, link, NULL, frames[k], J), POE_OK,
                         "jacobian");
            compare(f, jkeys[k], J, name);
        }
    }
done:
    fclose(f);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "data/golden";
    run(dir, "planar5r");
    run(dir, "ur5");
    run(dir, "tree17");
    return check_summary("test_golden");
}
