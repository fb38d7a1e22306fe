#include "PoreForce.hpp"

namespace msflow {

void PaperPoreForce::compute(const PoreForceInput& in, const std::vector<double>&, std::vector<Vec3>& ballForce,
                             std::vector<Vec3>& wallForce) const {
    const SphereLinks& L = in.links;
    const Index n = Index(in.pos.size());
    ballForce.assign(n, Vec3::Zero());
    wallForce.assign(in.walls.size(), Vec3::Zero());
    // Gathered on the receiving ball B: every sphere A that B intersects pushes it away from A's centre.
#pragma omp parallel for schedule(static)
    for (Index b = 0; b < n; ++b) {
        Vec3 f = Vec3::Zero();
        const double area = pi * in.radius[b] * in.radius[b];
        for (Index k = L.start[b]; k < L.start[b + 1]; ++k) {
            const Index a = L.other[k];
            const double d = L.distance[k];
            if (d >= in.sphereRadius[a] + in.radius[b] || d <= 0) continue;
            f += (in.pressure[a] * area / d) * (in.pos[b] - in.pos[a]);
        }
        ballForce[b] = f;
    }
    forEachOwnedInCallerOrder(L.part(), L.byCaller, n, [&](Index a) {
        const double rho = in.sphereRadius[a];
        for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k) {
            const double l = L.wallDistance[k];
            wallForce[L.wall[k]] += in.pressure[a] * pi * (rho * rho - l * l) * L.wallOutward[k];
        }
    });
    if (!L.part().whole()) {
        std::vector<double> sum(3 * wallForce.size());
        for (size_t w = 0; w < wallForce.size(); ++w)
            for (int i = 0; i < 3; ++i) sum[3 * w + i] = wallForce[w][i];
        L.part().sum(sum);
        for (size_t w = 0; w < wallForce.size(); ++w) wallForce[w] = Vec3(sum[3 * w], sum[3 * w + 1], sum[3 * w + 2]);
    }
}

}  // namespace msflow
