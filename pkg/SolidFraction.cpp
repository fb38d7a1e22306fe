#include "SolidFraction.hpp"

#include <algorithm>
#include <cmath>

namespace msflow {

namespace {
// Inlined into the loop below (lensVolume is its public face).
inline double lens(double r1, double r2, double d) {
    if (d >= r1 + r2) return 0;
    if (d <= std::abs(r1 - r2)) return sphereVolume(std::min(r1, r2));
    const double s = r1 + r2 - d;
    return pi * s * s * (d * d + 2 * d * (r1 + r2) - 3 * (r1 - r2) * (r1 - r2)) / (12 * d);
}
}  // namespace

double lensVolume(double r1, double r2, double d) { return lens(r1, r2, d); }

double capVolume(double r, double d) {
    if (d >= r) return 0;
    const double h = r - std::max(d, -r);
    return pi * h * h * (3 * r - h) / 3;
}

void computeSolidFractions(const SphereLinks& L, const std::vector<double>& radius, const std::vector<double>& sphereRadius,
                           std::vector<double>& phi) {
    const Index n = Index(radius.size());
    phi.resize(n);
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) {
        const double rho = sphereRadius[a];
        double solid = sphereVolume(radius[a]);
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k)
            if (L.member[k]) solid += lens(rho, radius[L.other[k]], L.distance[k]);
        // Corners make caps overlap; never let the wetted volume fall below the ball's own.
        double wet = sphereVolume(rho);
        for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k) wet -= capVolume(rho, L.wallDistance[k]);
        wet = std::max(wet, solid);
        phi[a] = std::clamp(solid / wet, 1e-3, 1.0);
    }
}

}  // namespace msflow
