// Uniform cell grid for O(N) neighbour search: every pair closer than the cell size lies in adjacent cells.
#pragma once
#include <vector>

#include "Types.hpp"

namespace msflow {

class CellGrid {
public:
    // Bins the points in cells of at least cellSize (larger if the box would need more than ~2 cells per point).
    void build(const std::vector<Vec3>& points, double cellSize);
    // Calls visit(j) for every point j in the 27 cells around point x.
    template <class Visit>
    void forEachNear(const Vec3& x, Visit&& visit) const;

private:
    int cellCoord(double x, int axis) const;
    Vec3 lower_ = Vec3::Zero();
    double invCell_ = 1.0;
    int dims_[3] = {1, 1, 1};
    std::vector<Index> cellStart_;  // CSR: points of cell c are order_[cellStart_[c] .. cellStart_[c+1])
    std::vector<Index> order_;
};

template <class Visit>
void CellGrid::forEachNear(const Vec3& x, Visit&& visit) const {
    const int cx = cellCoord(x[0], 0), cy = cellCoord(x[1], 1), cz = cellCoord(x[2], 2);
    for (int k = std::max(cz - 1, 0); k <= std::min(cz + 1, dims_[2] - 1); ++k)
        for (int j = std::max(cy - 1, 0); j <= std::min(cy + 1, dims_[1] - 1); ++j)
            for (int i = std::max(cx - 1, 0); i <= std::min(cx + 1, dims_[0] - 1); ++i) {
                const Index c = (Index(k) * dims_[1] + j) * dims_[0] + i;
                for (Index n = cellStart_[c]; n < cellStart_[c + 1]; ++n) visit(order_[n]);
            }
}

}  // namespace msflow
