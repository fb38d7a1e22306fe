#include "PressureLaw.hpp"

#include <algorithm>

namespace msflow {

void PaperPressureLaw::moduli(double fluidModulus, const std::vector<double>& phi, std::vector<double>& m) const {
    m.assign(phi.size(), fluidModulus);
}

void PorosityPressureLaw::moduli(double fluidModulus, const std::vector<double>& phi, std::vector<double>& m) const {
    m.resize(phi.size());
    // A sphere packed solid would give an infinite modulus; porosity is floored at 1%.
    for (size_t i = 0; i < phi.size(); ++i) m[i] = fluidModulus / std::max(1.0 - phi[i], 0.01);
}

std::unique_ptr<PressureLaw> makePressureLaw(PressureLawKind kind) {
    if (kind == PressureLawKind::Porosity) return std::make_unique<PorosityPressureLaw>();
    return std::make_unique<PaperPressureLaw>();
}

void applyUndrainedTerm(const std::vector<double>& modulus, const std::vector<double>& de, std::vector<double>& p) {
    const Index n = Index(p.size());
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) p[a] -= modulus[a] * de[a];
}

}  // namespace msflow
