// The pore fluid as a spring on the balls: the product K_f v of its stiffness with a displacement field.
//
// A ball's own spring, M (pi r^2)^2 / V_s (msflow.fluid_stiffness), is the diagonal of K_f. But a sphere's
// strain reads all its members at once and its pressure pushes all of them, so K_f couples every ball with
// the ~30 it shares spheres with, and its largest eigenvalue, which bounds the leapfrog step, comes from
// neighbours moving against each other: about 8 x the diagonal in the oedometer column (doc/method.md
// section 10). No closed form follows the fit's weights, images and sparse spheres, so the product is the
// fluid update itself, linearised: the strain fit of v, the undrained pressure law, the pore-force model.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "CellVolumeConstraint.hpp"
#include "FluidCore.hpp"

namespace msflow {

namespace {
// The products' stages sum over the cell, which on part of one would wait for cores that do not call them.
void requireWhole(bool partitioned, const char* name) {
    if (partitioned) throw std::logic_error(std::string(name) + ": not on a core holding part of a cell");
}
}  // namespace

std::vector<Vec3> FluidCore::fluidStiffnessProduct(const std::vector<Vec3>& callerV) const {
    requireWhole(partitioned(), "fluidStiffnessProduct");
    if (callerV.size() != radius_.size())
        throw std::invalid_argument("displacements: expected one per ball (" + std::to_string(radius_.size()) + "), got " +
                                    std::to_string(callerV.size()));
    if (std::any_of(callerV.begin(), callerV.end(), [](const Vec3& d) { return !d.allFinite(); }))
        throw std::invalid_argument("displacements: not all finite");
    if (diag_.updates == 0) throw std::runtime_error("fluidStiffnessProduct: call step() first (it needs the spheres' members)");
    const std::vector<Vec3> v = order_.toInner(callerV);
    const Index n = Index(v.size());
    double largest = 0;
    for (const Vec3& d : v) largest = std::max(largest, d.norm());
    std::vector<Vec3> out(n, Vec3::Zero());
    if (largest == 0 || meanRadius_ == 0) return out;
    // Small enough that the fit's log volume ratio is linear in it to round-off, far above round-off itself.
    const double scale = 1e-7 * meanRadius_ / largest;
    std::vector<Vec3> disp(n), pos(n);
    for (Index i = 0; i < n; ++i) {
        disp[i] = scale * v[i];
        pos[i] = refPos_[i] + disp[i];
    }
    const std::vector<Vec3> wallDisp(walls_.size(), Vec3::Zero());
    const SphereLinks& L = membership_.links();
    StrainFitResult fit = fitInputs();
    fitStrainIncrementsFromReference(L, refPos_, disp, wallDisp, fit);
    std::vector<double> pressure(n, 0.0);
    applyUndrainedTerm(modulus_, fit.volumetricIncrement, pressure);
    const std::vector<Vec3> inward = wallInwardNormals(L, pos, walls_);
    // The forces of the pressures minus those of zero pressures: a drained wall's held pressure, which its
    // images carry whatever the balls do, is no part of the spring.
    std::vector<Vec3> loaded, unloaded, wallLoaded, wallUnloaded;
    const std::vector<double> zero(n, 0.0);
    forceModel_->compute(PoreForceInput{L, pos, disp, refPos_, radius_, walls_, inward, pressure, fit, solidFraction_,
                                        sphereRadius_, wallDisp},
                         wettedArea_, loaded, wallLoaded);
    forceModel_->compute(PoreForceInput{L, pos, disp, refPos_, radius_, walls_, inward, zero, fit, solidFraction_,
                                        sphereRadius_, wallDisp},
                         wettedArea_, unloaded, wallUnloaded);
    for (Index i = 0; i < n; ++i) out[i] = -(loaded[i] - unloaded[i]) / scale;
    return order_.toCaller(out);
}

// A wall's own fluid spring is not the cell's M A_w A_j / V. With the balls held, a wall that moves strains only
// the spheres it cuts, so their pressures, which are what push it, rise several times more than the cell's mean
// (the cell-volume constraint brings the mean back to -M dV/V by lowering the interior's); and a drained wall
// holds its pressure, so it feels almost none. A servo that counts M A_w A_j / V then over- or undercorrects by
// that ratio at every step (doc/method.md section 10). Linearised as the ball product above: the fit of a wall
// displacement, the undrained term, the forces and the constraint's shift, as FluidCore::step orders them.
std::vector<double> FluidCore::wallFluidStiffness() const {
    requireWhole(partitioned(), "wallFluidStiffness");
    if (diag_.updates == 0) throw std::runtime_error("wallFluidStiffness: call step() first (it needs the spheres' members)");
    const size_t nw = walls_.size();
    const Index n = Index(radius_.size());
    std::vector<double> K(nw * nw, 0.0);
    if (nw == 0 || n == 0 || meanRadius_ == 0) return K;
    const double scale = 1e-7 * meanRadius_;
    const SphereLinks& L = membership_.links();
    const std::vector<Vec3> inward = wallInwardNormals(L, refPos_, walls_);
    const std::vector<Vec3> still(n, Vec3::Zero());
    const std::vector<double> zero(n, 0.0);
    const bool constrained = params_.cellVolumeConstraint && params_.forceModel == ForceModel::Consistent;
    StrainFitResult fit = fitInputs();
    std::vector<Vec3> balls, loaded, unloaded;
    for (size_t j = 0; j < nw; ++j) {
        std::vector<Vec3> wallDisp(nw, Vec3::Zero());
        wallDisp[j] = scale * inward[j];
        std::vector<Wall> moved = walls_;
        moved[j].position += wallDisp[j];
        fitStrainIncrementsFromReference(L, refPos_, still, wallDisp, fit);
        std::vector<double> pressure(n, 0.0);
        applyUndrainedTerm(modulus_, fit.volumetricIncrement, pressure);
        forceModel_->compute(PoreForceInput{L, refPos_, still, refPos_, radius_, moved, inward, pressure, fit, solidFraction_,
                                            sphereRadius_, wallDisp},
                             wettedArea_, balls, loaded);
        if (constrained) {
            CellVolumeConstraint constraint;  // its first call records the volume before the move
            std::vector<double> none(n, 0.0);
            std::vector<Vec3> noForce(nw, Vec3::Zero());
            constraint.apply(params_, walls_, refPos_, order_.innerOf(), radius_, ballVolumeSum_, zero, solidFraction_, none, noForce);
            constraint.apply(params_, moved, refPos_, order_.innerOf(), radius_, ballVolumeSum_, fit.volumetricIncrement, solidFraction_, pressure,
                             loaded);
        }
        forceModel_->compute(PoreForceInput{L, refPos_, still, refPos_, radius_, moved, inward, zero, fit, solidFraction_,
                                            sphereRadius_, wallDisp},
                             wettedArea_, balls, unloaded);
        for (size_t w = 0; w < nw; ++w) K[w * nw + j] = -(loaded[w] - unloaded[w]).dot(inward[w]) / scale;
    }
    return K;
}

}  // namespace msflow
