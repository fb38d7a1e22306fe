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

#include "FluidCore.hpp"

namespace msflow {

std::vector<Vec3> FluidCore::fluidStiffnessProduct(const std::vector<Vec3>& v) const {
    if (v.size() != radius_.size())
        throw std::invalid_argument("displacements: expected one per ball (" + std::to_string(radius_.size()) + "), got " +
                                    std::to_string(v.size()));
    if (std::any_of(v.begin(), v.end(), [](const Vec3& d) { return !d.allFinite(); }))
        throw std::invalid_argument("displacements: not all finite");
    if (diag_.updates == 0) throw std::runtime_error("fluidStiffnessProduct: call step() first (it needs the spheres' members)");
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
    StrainFitResult fit;
    fit.weight = fit_.weight;
    fit.wallWeight = fit_.wallWeight;
    fit.wantCurrent = forceModel_->needsStrainDerivative();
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
    return out;
}

}  // namespace msflow
