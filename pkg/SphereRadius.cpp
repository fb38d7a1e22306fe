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

RadiusStats radiusStats(const std::vector<double>& radius) {
    RadiusStats s;
    if (radius.empty()) return s;
    const auto [lo, hi] = std::minmax_element(radius.begin(), radius.end());
    s.smallest = *lo;
    s.largest = *hi;
    s.count = double(radius.size());
    for (double r : radius) s.sum += r;
    return s;
}

void measurementRadii(const std::vector<double>& radius, double factor, SphereRadiusRule rule, std::vector<double>& rho) {
    measurementRadii(radius, factor, rule, radiusStats(radius), rho);
}

void measurementRadii(const std::vector<double>& radius, double factor, SphereRadiusRule rule, const RadiusStats& cell,
                      std::vector<double>& rho) {
    const size_t n = radius.size();
    rho.resize(n);
    if (n == 0) return;
    if (rule == SphereRadiusRule::Ball || cell.smallest == cell.largest) {  // equal radii: both rules, to the last bit
        for (size_t i = 0; i < n; ++i) rho[i] = factor * radius[i];
        return;
    }
    const double shell = (factor - 1) * cell.sum / cell.count;
    for (size_t i = 0; i < n; ++i) rho[i] = radius[i] + shell;
}

}  // namespace msflow
