// Each ball's displacement over the last update relative to the grains around it: its own displacement less
// the affine motion of its measurement sphere's member balls at its reference position (their weighted
// least-squares displacement field, the ball itself left out, so that its own motion does not move its
// reference). A ball whose members do not span 3D (a fine rattler's few) takes the mean gradient of its linked
// spheres that are not sparse, as a sparse sphere borrows their strain.
//
// A rattler flying through its cage, or a ball of a drained wall's layer fluttering, moves the fluid around it
// relative to the grains; Darcy's law resists that with a drag on this relative motion, which the seepage
// force (the pressure gradient's, on the fluid's flow through the whole skeleton) does not contain. Affine
// motion, rigid motion included, gives zero to round-off; a ball with no member ball has no neighbours to move
// against, and zero.
#pragma once
#include <vector>

#include "Membership.hpp"
#include "StrainFit.hpp"

namespace msflow {

struct RelativeMotion {
    std::vector<Vec3> displacement;  // per ball [m]
    // Per ball, 1 + sum_b |c_b|, where its reference displacement is sum_b c_b u_b over the members b: a
    // Gershgorin bound of how much a mode of the balls' motion can exceed a ball's own motion relative to its
    // reference (2 for a ball at its members' centroid, more off it). A drag that takes out a fraction g of the
    // relative motion per step stays free of overshoot where g x reach <= 1 (msflow.relative_drag).
    std::vector<double> reach;
};

// refX, disp: the update's reference positions and displacements; fit: its strain fit (weights, gradients,
// sparse flags). out: per ball, in the core's order.
void relativeMotion(const SphereLinks& links, const std::vector<Vec3>& refX, const std::vector<Vec3>& disp,
                    const StrainFitResult& fit, RelativeMotion& out);

}  // namespace msflow
