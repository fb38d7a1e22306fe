#include "SpatialOrder.hpp"

#include "CellGrid.hpp"

namespace msflow {

void SpatialOrder::build(const std::vector<Vec3>& pos, double cellSize, bool spatial) {
    const Index n = Index(pos.size());
    callerOf_.resize(size_t(n));
    if (spatial && n > 0 && cellSize > 0) {
        CellGrid grid;
        grid.build(pos, cellSize);
        for (Index k = 0; k < n; ++k) callerOf_[size_t(k)] = grid.pointAt(k);
    } else {
        for (Index k = 0; k < n; ++k) callerOf_[size_t(k)] = k;
    }
    innerOf_.resize(size_t(n));
    for (Index k = 0; k < n; ++k) innerOf_[size_t(callerOf_[size_t(k)])] = k;
}

}  // namespace msflow
