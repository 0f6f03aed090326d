/* poe/kinematics.h - forward kinematics and Jacobians (product of
 * exponentials, paper section 2.1). */
#ifndef POE_KINEMATICS_H
#define POE_KINEMATICS_H

#include "poe/data.h"

/* Frames a Jacobian can be expressed in. Rows are (w, v) in all three. */
typedef enum poe_frame {
    POE_FRAME_SPATIAL = 0, /* space Jacobian J_s: the twist (w, v) of the link in base
                              coordinates, v the velocity of the point at the base origin
                              (Lynch & Park 5.1.1); the point is not used */
    POE_FRAME_BODY = 1,    /* body Jacobian J_b of a frame at the point with the link's
                              axes, in that frame (Lynch & Park 5.1.2) */
    POE_FRAME_WORLD = 2    /* angular velocity and velocity of the point, both in base axes */
} poe_frame;

/* Poses of all links: writes d->T, d->X (T_{0,i}) and d->s (columns of the
 * space Jacobian). q: n joint positions [rad or m]. */
poe_status poe_forward_kinematics(const poe_model *m, poe_data *d, const poe_real *q);

/* J (6 x n, row-major) of the point `point` [m] (in link `link`'s frame;
 * NULL = the frame origin) on link `link`, in the frame `frame`. Column j is
 * zero unless joint j is on the path from the base to the link. Runs
 * poe_forward_kinematics first. */
poe_status poe_jacobian(const poe_model *m, poe_data *d, const poe_real *q, int link,
                        const poe_real point[3], poe_frame frame, poe_real *J);

#endif
