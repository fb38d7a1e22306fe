// Least-squares displacement gradient of every measurement sphere (the paper's nine normal equations,
// written for displacement increments since the last fluid update instead of velocities: with leapfrog
// x(t+dt) - x(t) = v(t+dt/2) dt exactly, so the two agree and the fluid may run every k DEM steps).
//
// The fit is done in the reference configuration (positions at the last fluid update), so an affine motion
// is recovered exactly. Walls only know how they move along their normal (a plane cannot tell how it slides
// along itself): a wall member takes its normal motion from the wall and its tangential motion from the fit
// of the balls alone; the final fit then uses balls and walls together. With mirror members
// (SphereLinks::mirrors(), the work force model) a plane wall is instead represented by the images across it
// of the sphere's members, each moving as its ball's mirror image does: the wall then weighs in the fit as
// the missing half-space of fluid and grains would (doc/method.md section 10).
#pragma once
#include <vector>

#include "Membership.hpp"

namespace msflow {

struct StrainFitResult {
    // Input, kept by the caller: each ball's weight in the fits (FluidCore: its volume over the largest ball's,
    // left empty for equal balls; empty: 1 for all) and a wall member's (the mean ball weight). A fine ball
    // moves least affinely, rattling in its cage, and displaces the least fluid: weighted by its volume it
    // counts in the strain (and pressure-gradient) fits by the solid it moves (doc/method.md section 2).
    std::vector<double> weight;
    double wallWeight = 1.0;
    // Input, kept by the caller: one flag per wall, set where the wall is drained and its gap drains
    // (Parameters::drainedGap; empty: none). A member's image across such a wall stays out of the strain and
    // enters only the pressure-gradient fit (ballInverse, ballCentroid): a ball nearing a drained wall nears
    // its own image, and that pair's approach is the compression of the gap between the ball and the drain,
    // whose fluid the drain takes at once. Read as the sphere's compression, it raises the pressure that the
    // seepage force then pushes the ball to the wall with: real negative modes of the coupled system
    // (doc/method.md section 10, 8.).
    std::vector<unsigned char> drainedWall;
    std::vector<Mat3> gradient;               // fitted displacement gradient du_i/dX_j of the increment
    std::vector<double> volumetricIncrement;  // log of the members' volume ratio (> 0: expansion; see StrainFit.cpp)
    std::vector<Mat3> ballInverse;            // (pseudo-)inverse of the balls' (and images') scatter matrix, reused by the gradient fit
    std::vector<Vec3> ballCentroid;           // their reference centroid, relative to the sphere's reference centre
    // With wantCurrent: the members' (balls' and walls') scatter inverse and centroid in the current
    // configuration, whose log det the volumetric increment changes (the work force model's derivative).
    bool wantCurrent = false;
    std::vector<Mat3> currentInverse;
    std::vector<Vec3> currentCentroid;        // absolute position
    std::vector<unsigned char> degenerate;    // the member set did not span 3D: pseudo-inverse fallback used
    // Sparse: degenerate, fewer than six points (balls and walls, its own ball included) or six effective ones
    // ((sum w)^2 / sum w^2, the count for equal weights), or a set so flat
    // that det S < 0.01 (tr S / 3)^3. Such a sphere's own fit rests on its own ball's motion and two or three
    // others, so a rattler of a graded packing reads its flight as strain and its neighbours' pressures as
    // a steep gradient; it takes instead the mean volumetric increment of its linked spheres that are not
    // sparse (its own when none is); the consistent force model fits its pressure gradient to those spheres'
    // pressures (PoreForce.hpp, linkedPressureGradient).
    std::vector<unsigned char> sparse;
    std::vector<double> borrowed;             // scratch of the sparse spheres' pass
    long degenerateCount = 0, sparseCount = 0;
};

// The fit's weights of balls of these radii: (r / r_max)^3, and the mean of them for a wall member. For
// equal balls every weight is 1 to the last bit: *weight* is then left empty (the unweighted fit).
void fitWeights(const std::vector<double>& radius, std::vector<double>& weight, double& wallWeight);
// The weights alone, r_max the cell's largest radius: a core that holds part of a cell (Partition.hpp) then
// takes the wall weight, the mean of the cell's weights, from every core's sums.
void fitWeights(const std::vector<double>& radius, double largest, std::vector<double>& weight);

// (Pseudo-)inverse of a symmetric positive semi-definite 3x3 scatter matrix. A pivot below
// relTol * trace marks the member set as degenerate (fewer than four non-coplanar points); the fit is then
// restricted to the directions the members span and the strain in the others is set to zero.
Mat3 scatterInverse(const Mat3& scatter, double relTol, bool& degenerate);

// flags: one per wall, 1 where it is drained; left empty where none is.
void markDrainedWalls(const std::vector<Wall>& walls, std::vector<unsigned char>& flags);

void fitStrainIncrements(const SphereLinks& links, const std::vector<Vec3>& pos, const std::vector<Vec3>& disp,
                         const std::vector<Vec3>& wallDisp, StrainFitResult& out);
// Gives every sparse sphere the mean volumetric increment of its linked spheres that are not sparse.
void borrowSparseIncrements(const SphereLinks& links, StrainFitResult& out);

// value[a] of every sparse sphere a becomes the mean of value[b] over its linked spheres b that are not
// sparse (kept when it has none); scratch is reused memory. For scalars (strain increments) and vectors
// (pressure gradients).
template <class T>
void borrowFromNeighbours(const SphereLinks& L, const std::vector<unsigned char>& sparse, std::vector<T>& value,
                          std::vector<T>& scratch) {
    const Index n = Index(sparse.size());
    scratch.resize(n);
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) {
        scratch[a] = value[a];
        if (!sparse[a]) continue;
        T sum = value[a] * 0.0;
        long count = 0;
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
            const Index b = L.other[k];
            if (!L.link[k] || sparse[b]) continue;
            sum += value[b];
            ++count;
        }
        if (count) scratch[a] = sum / double(count);
    }
    for (Index a = 0; a < n; ++a)
        if (sparse[a]) value[a] = scratch[a];
}
// The same with the reference positions refPos[i] = pos[i] - disp[i] already computed (FluidCore keeps them).
void fitStrainIncrementsFromReference(const SphereLinks& links, const std::vector<Vec3>& refPos, const std::vector<Vec3>& disp,
                                      const std::vector<Vec3>& wallDisp, StrainFitResult& out);

}  // namespace msflow
