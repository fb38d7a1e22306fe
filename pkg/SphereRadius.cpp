#include "SphereRadius.hpp"

#include <algorithm>
#include <stdexcept>

namespace msflow {

SphereRadiusRule sphereRadiusRuleFromName(const std::string& name) {
    if (name == "ball") return SphereRadiusRule::Ball;
    if (name == "packing") return SphereRadiusRule::Packing;
    throw std::invalid_argument("sphereRadius: expected 'ball' or 'packing', got '" + name + "'");
}

std::string sphereRadiusRuleName(SphereRadiusRule rule) { return rule == SphereRadiusRule::Ball ? "ball" : "packing"; }

void measurementRadii(const std::vector<double>& radius, double factor, SphereRadiusRule rule, std::vector<double>& rho) {
    const size_t n = radius.size();
    rho.resize(n);
    if (n == 0) return;
    const auto [lo, hi] = std::minmax_element(radius.begin(), radius.end());
    if (rule == SphereRadiusRule::Ball || *lo == *hi) {  // equal radii: both rules, to the last bit
        for (size_t i = 0; i < n; ++i) rho[i] = factor * radius[i];
        return;
    }
    double sum = 0;
    for (double r : radius) sum += r;
    const double shell = (factor - 1) * sum / double(n);
    for (size_t i = 0; i < n; ++i) rho[i] = radius[i] + shell;
}

}  // namespace msflow
