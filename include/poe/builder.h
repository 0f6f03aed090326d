/* poe/builder.h - building a model at run time, body by body.
 *
 * A builder holds the model being built and the bodies added so far: body 0
 * is the base; every other body hangs from an earlier one by a revolute,
 * prismatic or fixed joint. A revolute or prismatic joint makes a new link
 * (a degree of freedom); a fixed joint folds its body into the link that
 * carries its parent: the inertia is added to that link's, and the body
 * stays addressable as a frame on it (URDF links attached by fixed joints).
 * Bodies fixed to the base add nothing to the dynamics. All storage is the
 * caller's; poe_builder_finish() runs poe_model_validate(). */
#ifndef POE_BUILDER_H
#define POE_BUILDER_H

#include "poe/model.h"

typedef enum poe_joint_type {
    POE_JOINT_REVOLUTE = 0,
    POE_JOINT_PRISMATIC = 1,
    POE_JOINT_FIXED = 2
} poe_joint_type;

typedef struct poe_builder {
    poe_model *model;                              /* the model being built */
    int        nbodies;                            /* bodies so far, the base included */
    int        link[POE_MAX_BODIES];               /* link carrying body b; -1 = base */
    int        joint[POE_MAX_BODIES];              /* joint that made body b; -1 = fixed or base */
    poe_transform offset[POE_MAX_BODIES];          /* pose of body b in that link's frame */
} poe_builder;

/* Starts an empty model (n = 0) with the given gravity [m/s^2] (NULL for
 * (0, 0, -9.81)). */
poe_status poe_builder_init(poe_builder *b, poe_model *model, const poe_real gravity[3]);

/* Adds a body hanging from body `parent` by a joint of the given type whose
 * frame is at M (pose in the parent body's frame at q = 0); the body's frame
 * is the joint frame, and `axis` (unit, in that frame; ignored for fixed
 * joints, may then be NULL) is the rotation axis through its origin or the
 * direction of translation. G (NULL for massless) is the body's inertia in
 * its own frame. Limits are +-infinity until poe_builder_set_limits(). The
 * new body's index goes to *body (may be NULL). M must be rigid
 * (POE_ERR_TRANSFORM), as poe_model_validate() requires of the joints' M,
 * and the new frame finite (POE_ERR_NONFINITE); on any error the builder
 * is left as it was. */
poe_status poe_builder_add(poe_builder *b, int parent, poe_joint_type type,
                           const poe_transform *M, const poe_real axis[3],
                           const poe_inertia *G, int *body);

/* Limits of the joint that made `body` (a revolute or prismatic one):
 * position [rad or m] (lower <= upper, +-INFINITY for none), velocity and
 * effort (> 0, INFINITY for none). */
poe_status poe_builder_set_limits(poe_builder *b, int body, poe_real lower, poe_real upper,
                                  poe_real velocity, poe_real effort);

/* Marks the joint that made `body` passive (1) or actuated (0). */
poe_status poe_builder_set_passive(poe_builder *b, int body, int passive);

/* The link carrying `body` (-1 for the base) and the body's pose in that
 * link's frame. */
poe_status poe_builder_frame(const poe_builder *b, int body, int *link, poe_transform *T);

/* Validates the model; POE_ERR_SIZE if it has no joint. */
poe_status poe_builder_finish(const poe_builder *b);

#endif
