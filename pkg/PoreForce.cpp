#include "PoreForce.hpp"

namespace msflow {

Vec3 pressureGradient(const PoreForceInput& in, Index a) {
    const SphereLinks& L = in.links;
    const Vec3 origin = in.pos[a] - in.disp[a];
    const Vec3& centroid = in.fit.ballCentroid[a];
    Vec3 moment = in.pressure[a] * (-centroid);
    for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
        if (!L.member[k]) continue;
        const Index b = L.other[k];
        moment += in.pressure[b] * (in.pos[b] - in.disp[b] - origin - centroid);
    }
    return in.fit.ballInverse[a] * moment;
}

std::unique_ptr<PoreForceModel> makePoreForceModel(ForceModel kind) {
    if (kind == ForceModel::Paper) return std::make_unique<PaperPoreForce>();
    return std::make_unique<ConsistentPoreForce>();
}

}  // namespace msflow
