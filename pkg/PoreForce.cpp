#include "PoreForce.hpp"

namespace msflow {

std::unique_ptr<PoreForceModel> makePoreForceModel(ForceModel kind) {
    if (kind == ForceModel::Paper) return std::make_unique<PaperPoreForce>();
    if (kind == ForceModel::Work) return std::make_unique<WorkPoreForce>();
    return std::make_unique<ConsistentPoreForce>();
}

bool linkedPressureGradient(const PoreForceInput& in, Index a, Vec3& gradient) {
    const SphereLinks& L = in.links;
    const double* w = in.fit.weight.empty() ? nullptr : in.fit.weight.data();
    double n = 0, count = 0, su = 0;
    Vec3 sx = Vec3::Zero();
    auto linked = [&](auto f) {
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
            const Index b = L.other[k];
            if (L.link[k] && !in.fit.sparse[b]) f(b, w ? w[b] : 1.0, Vec3(in.refPos[b] - in.refPos[a]));
        }
    };
    linked([&](Index b, double wb, const Vec3& x) {
        n += wb;
        count += 1;
        su += wb * in.pressure[b];
        sx += wb * x;
    });
    if (count < 4) return false;
    const Vec3 centroid = sx / n;
    const double mean = su / n;
    Mat3 scatter = Mat3::Zero();
    Vec3 moment = Vec3::Zero();
    linked([&](Index b, double wb, const Vec3& x) {
        const Vec3 d = x - centroid;
        scatter.noalias() += wb * d * d.transpose();
        moment += wb * (in.pressure[b] - mean) * d;
    });
    bool flat;
    gradient = scatterInverse(scatter, 1e-6, flat) * moment;
    return true;
}

}  // namespace msflow
