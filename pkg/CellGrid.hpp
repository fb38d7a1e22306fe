// Uniform cell grid for O(N) neighbour search: every pair closer than the cell size lies in adjacent cells.
#pragma once
#include <vector>

#include "Types.hpp"

namespace msflow {

class CellGrid {
public:
    // Bins the points in cells of at least cellSize. A few points far from the rest (a ball flying away) do
    // not size the grid: they are clamped into its boundary cells, which keeps every pair closer than the
    // cell size in adjacent cells (clamping never separates neighbours). Only a cloud that is sparse as a
    // whole gets larger cells (at most ~2 cells per point).
    void build(const std::vector<Vec3>& points, double cellSize);
    // Calls visit(j) for every point j in the 27 cells around point x.
    template <class Visit>
    void forEachNear(const Vec3& x, Visit&& visit) const {
        forEachSlotNear(x, [&](Index slot) { visit(order_[slot]); });
    }
    // The same by slot: the points in cell order, slot k holding point pointAt(k). Data copied in slot order
    // is read in sequence by a search, where the points' own order would scatter it over memory.
    template <class Visit>
    void forEachSlotNear(const Vec3& x, Visit&& visit) const;
    Index pointAt(Index slot) const { return order_[slot]; }
    Index points() const { return Index(order_.size()); }
    Index cellCount() const { return Index(dims_[0]) * dims_[1] * dims_[2]; }
    double cellSize() const { return 1.0 / invCell_; }

private:
    int cellCoord(double x, int axis) const;
    void chooseBox(const std::vector<Vec3>& points, double cellSize);
    Vec3 lower_ = Vec3::Zero();
    double invCell_ = 1.0;
    int dims_[3] = {1, 1, 1};
    std::vector<Index> cellStart_;  // CSR: points of cell c are order_[cellStart_[c] .. cellStart_[c+1])
    std::vector<Index> order_;
    std::vector<Index> cellOf_, fill_;  // scratch, kept so that a rebuild does not allocate
    std::vector<double> coord_;
};

template <class Visit>
void CellGrid::forEachSlotNear(const Vec3& x, Visit&& visit) const {
    const int cx = cellCoord(x[0], 0), cy = cellCoord(x[1], 1), cz = cellCoord(x[2], 2);
    for (int k = std::max(cz - 1, 0); k <= std::min(cz + 1, dims_[2] - 1); ++k)
        for (int j = std::max(cy - 1, 0); j <= std::min(cy + 1, dims_[1] - 1); ++j)
            for (int i = std::max(cx - 1, 0); i <= std::min(cx + 1, dims_[0] - 1); ++i) {
                const Index c = (Index(k) * dims_[1] + j) * dims_[0] + i;
                for (Index n = cellStart_[c]; n < cellStart_[c + 1]; ++n) visit(n);
            }
}

}  // namespace msflow
