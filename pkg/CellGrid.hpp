// Uniform cell grid for O(N) neighbour search: every pair closer than the cell size lies in adjacent cells.
#pragma once
#include <algorithm>
#include <cmath>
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
    // Calls visitRun(first, end) for the slots [first, end) of each row of cells along x that comes within
    // reach of x, for any cell size: cells of half the reach visit about half the volume the 27 cells of a
    // full reach do. The boundary cells, which hold the clamped stray points, count as reaching to infinity.
    template <class VisitRun>
    void forEachRunWithin(const Vec3& x, double reach, VisitRun&& visitRun) const;
    Index pointAt(Index slot) const { return order_[slot]; }
    Index points() const { return Index(order_.size()); }
    Index cellCount() const { return Index(dims_[0]) * dims_[1] * dims_[2]; }
    double cellSize() const { return cell_; }

private:
    int cellCoord(double x, int axis) const;
    double gapToCell(double x, int cell, int axis) const;
    void chooseBox(const std::vector<Vec3>& points, double cellSize);
    Vec3 lower_ = Vec3::Zero();
    double invCell_ = 1.0, cell_ = 1.0;  // 1 / cell size, and the size
    int dims_[3] = {1, 1, 1};
    std::vector<Index> cellStart_;  // CSR: points of cell c are order_[cellStart_[c] .. cellStart_[c+1])
    std::vector<Index> order_;
    std::vector<Index> cellOf_, fill_;  // scratch, kept so that a rebuild does not allocate
    std::vector<double> coord_;
};

inline int CellGrid::cellCoord(double x, int axis) const {
    const double c = std::floor((x - lower_[axis]) * invCell_);
    // Clamped as a double first: a point far outside the box would overflow the int.
    return int(std::clamp(c, 0.0, double(dims_[axis] - 1)));
}

// How far x lies outside the cell's slab along the axis (0 inside; the boundary cells have no outer face).
inline double CellGrid::gapToCell(double x, int cell, int axis) const {
    const double lo = lower_[axis] + cell * cell_, hi = lo + cell_;
    const double below = cell > 0 ? lo - x : 0.0, above = cell < dims_[axis] - 1 ? x - hi : 0.0;
    return std::max({0.0, below, above});
}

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

template <class VisitRun>
void CellGrid::forEachRunWithin(const Vec3& x, double reach, VisitRun&& visitRun) const {
    const int x0 = cellCoord(x[0] - reach, 0), x1 = cellCoord(x[0] + reach, 0);
    const int y0 = cellCoord(x[1] - reach, 1), y1 = cellCoord(x[1] + reach, 1);
    const int z0 = cellCoord(x[2] - reach, 2), z1 = cellCoord(x[2] + reach, 2);
    const double reach2 = reach * reach * (1 + 1e-12);  // the slack covers a point rounded onto its cell's face
    for (int k = z0; k <= z1; ++k) {
        const double gz = gapToCell(x[2], k, 2);
        if (gz * gz >= reach2) continue;
        for (int j = y0; j <= y1; ++j) {
            const double gy = gapToCell(x[1], j, 1);
            if (gy * gy + gz * gz >= reach2) continue;
            const Index row = (Index(k) * dims_[1] + j) * dims_[0];
            visitRun(cellStart_[row + x0], cellStart_[row + x1 + 1]);
        }
    }
}

}  // namespace msflow
