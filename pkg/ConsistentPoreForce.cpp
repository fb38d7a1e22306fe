#include "PoreForce.hpp"

#include <algorithm>

namespace msflow {

void ConsistentPoreForce::compute(const PoreForceInput& in, const std::vector<double>& area, std::vector<Vec3>& ballForce,
                                  std::vector<Vec3>& wallForce) const {
    const SphereLinks& L = in.links;
    const Index n = Index(in.pos.size());
    ballForce.resize(n);
    std::vector<Vec3>& gradient = gradient_;
    gradient.resize(n);
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) gradient[a] = pressureGradient(in, a);
    if (in.fit.sparseCount) {
#pragma omp parallel for schedule(static)
        for (Index a = 0; a < n; ++a)
            if (in.fit.sparse[a] && !linkedPressureGradient(in, a, gradient[a])) gradient[a] = Vec3::Zero();
    }
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) ballForce[a] = -(sphereVolume(in.radius[a]) / in.solidFraction[a]) * gradient[a];
    const size_t nw = in.walls.size();
    // Each sphere's pressure is carried to the wall along its fitted gradient, so a linear field is exact.
    std::vector<double> weighted(nw, 0.0), weight(nw, 0.0);
    forEachOwnedInCallerOrder(L.part(), L.byCaller, n, [&](Index a) {
        if (L.wallStart[a + 1] == L.wallStart[a]) return;
        const double rho = in.sphereRadius[a];
        const Vec3& grad = gradient[a];
        for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k) {
            const double l = L.wallDistance[k];
            const double disc = pi * (rho * rho - l * l);
            weighted[L.wall[k]] += disc * (in.pressure[a] + grad.dot(L.wallFoot[k] - in.pos[a]));
            weight[L.wall[k]] += disc;
        }
    });
    L.part().sum(weighted);
    L.part().sum(weight);
    wallForce.assign(nw, Vec3::Zero());
    std::vector<double> layerPerDisc(nw, 0.0);  // a drained wall's layer force per unit of cut disc [Pa]
    for (size_t w = 0; w < nw; ++w) {
        if (!(weight[w] > 0)) continue;
        const double atWall = weighted[w] / weight[w];
        if (!in.walls[w].drained) {
            wallForce[w] = -(atWall * area[w]) * in.wallInward[w];
            continue;
        }
        // A drained wall holds its pressure; the fitted field reaches it at atWall. The drop between them lies
        // in a layer thinner than a sphere, which no fit resolves: its seepage force, (atWall - p_D) x area
        // towards the wall, pushes the balls whose spheres cut the wall onto it (shared as their cut discs),
        // as a closed wall would have taken it. The fluid's forces then sum to zero with drained walls too, and
        // a drained wall's contacts carry the total stress. Where wall images stand for the wall, their odd
        // pressures give the cutting spheres that push through the fitted gradient instead (0.9 of it for a
        // uniform pressure, PoreForceTest), and the layer adds nothing.
        wallForce[w] = -(in.walls[w].drainedPressure * area[w]) * in.wallInward[w];
        layerPerDisc[w] = (atWall - in.walls[w].drainedPressure) * area[w] / weight[w];
    }
    if (std::all_of(layerPerDisc.begin(), layerPerDisc.end(), [](double f) { return f == 0; })) return;
    const bool imaged = !L.wallMirrored.empty();
    for (Index a = 0; a < n; ++a) {
        const double rho = in.sphereRadius[a];
        for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k) {
            const Index w = L.wall[k];
            if (layerPerDisc[w] == 0 || (imaged && L.wallMirrored[k])) continue;
            const double l = L.wallDistance[k];
            ballForce[a] -= (layerPerDisc[w] * pi * (rho * rho - l * l)) * in.wallInward[w];
        }
    }
}

}  // namespace msflow
