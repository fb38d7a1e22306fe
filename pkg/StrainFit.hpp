// Least-squares displacement gradient of every measurement sphere (the paper's nine normal equations,
// written for displacement increments since the last fluid update instead of velocities: with leapfrog
// x(t+dt) - x(t) = v(t+dt/2) dt exactly, so the two agree and the fluid may run every k DEM steps).
//
// The fit is done in the reference configuration (positions at the last fluid update), so an affine motion
// is recovered exactly. Walls only know how they move along their normal (a plane cannot tell how it slides
// along itself): a wall member takes its normal motion from the wall and its tangential motion from the fit
// of the balls alone; the final fit then uses balls and walls together.
#pragma once
#include <vector>

#include "Membership.hpp"

namespace msflow {

struct StrainFitResult {
    std::vector<Mat3> gradient;               // fitted displacement gradient du_i/dX_j of the increment
    std::vector<double> volumetricIncrement;  // its trace (> 0: expansion)
    std::vector<Mat3> ballInverse;            // (pseudo-)inverse of the balls' scatter matrix, reused by the gradient fit
    std::vector<Vec3> ballCentroid;           // balls' reference centroid, relative to the sphere's reference centre
    std::vector<unsigned char> degenerate;    // the member set did not span 3D: pseudo-inverse fallback used
    long degenerateCount = 0;
};

// (Pseudo-)inverse of a symmetric positive semi-definite 3x3 scatter matrix. A pivot below
// relTol * trace marks the member set as degenerate (fewer than four non-coplanar points); the fit is then
// restricted to the directions the members span and the strain in the others is set to zero.
Mat3 scatterInverse(const Mat3& scatter, double relTol, bool& degenerate);

void fitStrainIncrements(const SphereLinks& links, const std::vector<Vec3>& pos, const std::vector<Vec3>& disp,
                         const std::vector<Vec3>& wallDisp, StrainFitResult& out);
// The same with the reference positions refPos[i] = pos[i] - disp[i] already computed (FluidCore keeps them).
void fitStrainIncrementsFromReference(const SphereLinks& links, const std::vector<Vec3>& refPos, const std::vector<Vec3>& disp,
                                      const std::vector<Vec3>& wallDisp, StrainFitResult& out);

}  // namespace msflow
