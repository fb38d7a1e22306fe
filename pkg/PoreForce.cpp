#include "PoreForce.hpp"

namespace msflow {

std::unique_ptr<PoreForceModel> makePoreForceModel(ForceModel kind) {
    if (kind == ForceModel::Paper) return std::make_unique<PaperPoreForce>();
    if (kind == ForceModel::Work) return std::make_unique<WorkPoreForce>();
    return std::make_unique<ConsistentPoreForce>();
}

}  // namespace msflow
