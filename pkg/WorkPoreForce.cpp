#include "PoreForce.hpp"

namespace msflow {

void WorkPoreForce::compute(const PoreForceInput& in, const std::vector<double>& area, std::vector<Vec3>& ballForce,
                            std::vector<Vec3>& wallForce) const {
    ConsistentPoreForce::compute(in, area, ballForce, wallForce);  // the walls' forces; the balls' are redone
    const SphereLinks& L = in.links;
    const StrainFitResult& fit = in.fit;
    const Index n = Index(in.pos.size());
    auto share = [&](Index a) { return sphereVolume(in.radius[a]) / in.solidFraction[a]; };
    auto weightOf = [&](Index b) { return fit.weight.empty() ? 1.0 : fit.weight[b]; };  // the fit's member weight
    auto ownFit = [&](Index a) { return !fit.degenerate[a] && !fit.sparse[a] && !fit.currentInverse.empty(); };
    double weighted = 0, weight = 0;
    forEachInCallerOrder(L.byCaller, n, [&](Index a) {
        if (!ownFit(a)) return;
        weighted += share(a) * in.pressure[a];
        weight += share(a);
    });
    const double mean = weight > 0 ? weighted / weight : 0.0;
    ballForce.assign(n, Vec3::Zero());
    // Scattered from each sphere to its members (its own ball, point 0 of its fit, included).
    forEachInCallerOrder(L.byCaller, n, [&](Index a) {
        if (!ownFit(a)) return;
        const double w = share(a) * (in.pressure[a] - mean);
        if (w == 0) return;
        const Mat3& inv = fit.currentInverse[a];
        const Vec3& c = fit.currentCentroid[a];
        ballForce[a] += weightOf(a) * w * (inv * (in.pos[a] - c));
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
            if (!L.member[k]) continue;
            const Index b = L.other[k];
            ballForce[b] += weightOf(b) * w * (inv * (in.pos[b] - c));
        }
        if (!L.mirrors()) return;
        // An image moves as its ball's mirror image: its derivative reaches the ball reflected.
        for (Index m = L.mirrorStart[a]; m < L.mirrorStart[a + 1]; ++m) {
            const Index b = L.mirrorBall[m];
            const unsigned mask = L.mirrorMask[m];
            const Vec3 image = imageAcross(L, a, mask, in.pos[b], [&](Index k) -> const Vec3& { return L.wallFoot[k]; });
            ballForce[b] += forceFromImage(L, a, mask, weightOf(b) * w * (inv * (image - c)));
        }
    });
}

}  // namespace msflow
