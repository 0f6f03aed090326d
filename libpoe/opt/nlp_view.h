/* nlp_view.h - what the Hessian (hessian.c) reads of an NLP (internal to
 * libpoe_opt; the accessors are at the end of nlp.c). */
#ifndef POE_OPT_NLP_VIEW_H
#define POE_OPT_NLP_VIEW_H

#include "poe/opt.h"

/* The NLP at an iterate x: pointers into the poe_nlp, valid until the
 * next evaluation. */
typedef struct poe_nlp_view {
    const poe_opt_problem   *pb;
    const poe_model         *model;  /* with the payload at x's mass */
    const poe_trajectory    *tr;
    const poe_effort_config *cfg;    /* quadrature points, weights, drives, dtau/dm model */
    poe_data                *d;      /* scratch */
    const poe_real          *P;      /* control points (m x n) at x */
    poe_real                 T, mass;
    int                      nxt, ixT, ixm, nx, ng; /* ixT, ixm: -1 when not variables */
} poe_nlp_view;

/* Unpacks x (nx values) into the NLP and describes it. */
poe_status poe_nlp_view_at(poe_nlp *nlp, const double *x, poe_nlp_view *v);

/* The same without an iterate (P, T and mass are not set). */
void poe_nlp_view_of(poe_nlp *nlp, poe_nlp_view *v);

/* The basis at check time k: B, B', B'' in s (3 x (p + 1) values) of the
 * control points first .. first + p. */
const poe_real *poe_nlp_check_basis(const poe_nlp *nlp, int k, int *first);

#endif
