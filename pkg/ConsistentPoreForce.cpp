#include "PoreForce.hpp"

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
    if (in.fit.sparseCount) borrowFromNeighbours(L, in.fit.sparse, gradient, borrowed_);
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) ballForce[a] = -(sphereVolume(in.radius[a]) / in.solidFraction[a]) * gradient[a];
    const size_t nw = in.walls.size();
    // Each sphere's pressure is carried to the wall along its fitted gradient, so a linear field is exact.
    std::vector<double> weighted(nw, 0.0), weight(nw, 0.0);
    for (Index a = 0; a < n; ++a) {
        if (L.wallStart[a + 1] == L.wallStart[a]) continue;
        const double rho = in.sphereRadius[a];
        const Vec3& grad = gradient[a];
        for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k) {
            const double l = L.wallDistance[k];
            const double disc = pi * (rho * rho - l * l);
            weighted[L.wall[k]] += disc * (in.pressure[a] + grad.dot(L.wallFoot[k] - in.pos[a]));
            weight[L.wall[k]] += disc;
        }
    }
    wallForce.assign(nw, Vec3::Zero());
    for (size_t w = 0; w < nw; ++w) {
        if (!(weight[w] > 0)) continue;
        const double u = in.walls[w].drained ? in.walls[w].drainedPressure : weighted[w] / weight[w];
        wallForce[w] = -(u * area[w]) * in.wallInward[w];
    }
}

}  // namespace msflow
