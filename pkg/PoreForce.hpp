// Pore forces on balls and walls. A force model is one class: new physics does not touch the other stages.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "Parameters.hpp"
#include "StrainFit.hpp"

namespace msflow {

struct PoreForceInput {
    const SphereLinks& links;
    const std::vector<Vec3>& pos;
    const std::vector<Vec3>& disp;  // since the last update: pos - disp is the reference configuration
    const std::vector<Vec3>& refPos;  // pos - disp, computed once
    const std::vector<double>& radius;
    const std::vector<Wall>& walls;
    const std::vector<Vec3>& wallInward;
    const std::vector<double>& pressure;
    const StrainFitResult& fit;
    const std::vector<double>& solidFraction;
    const std::vector<double>& sphereRadius;
    const std::vector<Vec3>& wallDisp;  // since the last update, like disp
};

// A pressure u as an image across sphere a's walls in mask (SphereLinks::mirrorMask) carries it: reflected
// oddly about a drained wall's pressure, evenly at a closed wall (the Darcy network's images).
inline double imagePressure(const PoreForceInput& in, Index a, unsigned mask, double u) {
    forEachReflection(in.links, a, mask, [&](Index k) {
        const Wall& wall = in.walls[in.links.wall[k]];
        if (wall.drained) u = 2 * wall.drainedPressure - u;
    });
    return u;
}

class PoreForceModel {
public:
    virtual ~PoreForceModel() = default;
    virtual std::string name() const = 0;
    virtual bool needsWettedAreas() const = 0;
    // A force that is a derivative of the spheres' strains: the strain fit then keeps its members' scatter
    // inverse and centroid in the current configuration (StrainFitResult::currentInverse).
    virtual bool needsStrainDerivative() const { return false; }
    virtual void compute(const PoreForceInput& in, const std::vector<double>& wettedArea, std::vector<Vec3>& ballForce,
                         std::vector<Vec3>& wallForce) const = 0;
};

// The paper as written: sphere A pushes every other member ball B outwards from its centre with
// p_A pi r_B^2, and every wall it cuts with p_A pi ((2R)^2 - L^2) along the wall's outward normal.
class PaperPoreForce : public PoreForceModel {
public:
    std::string name() const override { return "paper"; }
    bool needsWettedAreas() const override { return false; }
    void compute(const PoreForceInput& in, const std::vector<double>& area, std::vector<Vec3>& ballForce,
                 std::vector<Vec3>& wallForce) const override;
};

// Consistent with Terzaghi's principle: a wall feels the pressure at it times its wetted area (the
// cut-disc-weighted mean over the spheres it cuts of their pressure carried to the wall along their fitted
// gradient, or its drained pressure); ball A feels the seepage force
// -(V_A / phi_A) grad u, its share of the mixture volume times the least-squares pressure gradient of its
// sphere (a sparse sphere's, StrainFit.hpp, from its linked spheres: linkedPressureGradient). A uniform
// pressure thus loads every wall with u x area and leaves every ball unloaded.
class ConsistentPoreForce : public PoreForceModel {
public:
    std::string name() const override { return "consistent"; }
    bool needsWettedAreas() const override { return true; }
    void compute(const PoreForceInput& in, const std::vector<double>& area, std::vector<Vec3>& ballForce,
                 std::vector<Vec3>& wallForce) const override;

private:
    mutable std::vector<Vec3> gradient_;  // scratch: every sphere's pressure gradient, reused for the walls
};

// The virtual work of the pressures on the strain measure: ball i feels
//   F_i = sum over the spheres A it is a member of (its own included, and through its wall images) of
//         W_A (u_A - u_mean) dEps_A/dx_i,
// with dEps_A/dx_i = w_i S_A^-1 (x_i - c_A) the derivative of the log-volume strain (half log det of the members'
// scatter S_A = sum w_j (x_j - c_A)(x_j - c_A)^T about their weighted centroid c_A, in the current
// configuration; an image's derivative reaches its ball reflected), W_A = V_A^ball / phi_A the sphere's share
// of the mixture and u_mean the mean of u weighted by W. Undrained, u_A = -M eps_A, this is minus the gradient
// of the fluid's energy sum W_A (u_A - u_mean)^2 / (2 M) (its mean part being the cell's, which the walls
// carry), so the coupling is conservative: symmetric to round-off between balls, by walls too with
// wallImages (a wall's foot point moves with the sphere's own ball, so without images it is not quite). But
// it is not the seepage force by a wall: no ball centre comes nearer to a wall than its radius, so the
// spheres around a ball there are lopsided even with the images and their derivatives do not cancel; a
// pressure away from the mean then pushes the wall's balls onto the wall or off it (the balls of a box under
// a linear field get 0.8 of -V grad u in all with images, 0.3 without). A consolidation drains far too fast
// with it (doc/method.md section 10): a finding, not a model to use. A uniform pressure leaves every ball
// unloaded. Walls: as ConsistentPoreForce. Degenerate and sparse spheres add no force (their strain is not
// their own members' function).
class WorkPoreForce : public ConsistentPoreForce {
public:
    std::string name() const override { return "work"; }
    bool needsStrainDerivative() const override { return true; }
    void compute(const PoreForceInput& in, const std::vector<double>& area, std::vector<Vec3>& ballForce,
                 std::vector<Vec3>& wallForce) const override;
};

std::unique_ptr<PoreForceModel> makePoreForceModel(ForceModel kind);

// Pressure gradient of sphere a fitted to its member balls' pressures with the strain fit's weights (reuses
// its inverse and centroid), and with wall images to theirs (imagePressure). Inline, so that the force models' loops inline it.
inline Vec3 pressureGradient(const PoreForceInput& in, Index a) {
    const SphereLinks& L = in.links;
    const Vec3& origin = in.refPos[a];
    const Vec3& centroid = in.fit.ballCentroid[a];
    const double* w = in.fit.weight.empty() ? nullptr : in.fit.weight.data();
    Vec3 moment = (w ? w[a] * in.pressure[a] : in.pressure[a]) * (-centroid);
    for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
        if (!L.member[k]) continue;
        const Index b = L.other[k];
        moment += (w ? w[b] * in.pressure[b] : in.pressure[b]) * (in.refPos[b] - origin - centroid);
    }
    if (L.mirrors())
        for (Index m = L.mirrorStart[a]; m < L.mirrorStart[a + 1]; ++m) {
            const Index b = L.mirrorBall[m];
            const unsigned mask = L.mirrorMask[m];
            const Vec3 image = imageAcross(L, a, mask, in.refPos[b], [&](Index k) { return Vec3(L.wallFoot[k] - in.wallDisp[L.wall[k]]); });
            moment += (w ? w[b] : 1.0) * imagePressure(in, a, mask, in.pressure[b]) * (image - origin - centroid);
        }
    return in.fit.ballInverse[a] * moment;
}

// Pressure gradient at the centre of sparse sphere a, whose own members are too few to fit one (StrainFit.hpp):
// the least-squares plane through the pressures of its linked spheres that are not sparse, at their reference
// centres, with the fit's weights (pseudo-inverse where they do not span 3D); false when fewer than four
// such spheres are linked (its ball then feels no seepage force). Its ball is most often a rattler of a
// graded packing, held by no contact: moving towards some of those centres it compresses their spheres and
// leaves the others, so this gradient turns against its motion. The mean of those spheres' own gradients,
// taken at their centres on all sides of it, need not: with it, rattlers of a sealed graded box were driven
// through their cages at up to 1.6 m/s (doc/method.md section 9).
bool linkedPressureGradient(const PoreForceInput& in, Index a, Vec3& gradient);

}  // namespace msflow
