#include "CellGrid.hpp"

#include <algorithm>
#include <cmath>

namespace msflow {

int CellGrid::cellCoord(double x, int axis) const {
    const int c = int(std::floor((x - lower_[axis]) * invCell_));
    return std::clamp(c, 0, dims_[axis] - 1);
}

void CellGrid::build(const std::vector<Vec3>& points, double cellSize) {
    const Index n = Index(points.size());
    Vec3 lo = Vec3::Constant(0), hi = Vec3::Constant(0);
    if (n > 0) {
        lo = hi = points[0];
        for (const auto& p : points) {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
    }
    const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(1e-300));
    // Sparse clouds would otherwise allocate a huge, empty grid: grow the cells until there are <= ~2 per point.
    double h = (cellSize > 0 && std::isfinite(cellSize)) ? cellSize : 1.0;
    auto cellsFor = [&](double hh) {
        double c = 1;
        for (int a = 0; a < 3; ++a) c *= std::floor(extent[a] / hh) + 1;
        return c;
    };
    const double maxCells = std::max<double>(27, 2.0 * double(n));
    while (cellsFor(h) > maxCells) h *= 1.25;  // terminates: h grows past every extent
    lower_ = lo;
    invCell_ = 1.0 / h;
    for (int a = 0; a < 3; ++a) dims_[a] = int(std::floor(extent[a] / h)) + 1;
    const Index cells = Index(dims_[0]) * dims_[1] * dims_[2];
    cellStart_.assign(cells + 1, 0);
    std::vector<Index> cellOf(n);
    for (Index i = 0; i < n; ++i) {
        const Vec3& p = points[i];
        cellOf[i] = (Index(cellCoord(p[2], 2)) * dims_[1] + cellCoord(p[1], 1)) * dims_[0] + cellCoord(p[0], 0);
        ++cellStart_[cellOf[i] + 1];
    }
    for (Index c = 0; c < cells; ++c) cellStart_[c + 1] += cellStart_[c];
    order_.resize(n);
    std::vector<Index> fill(cellStart_.begin(), cellStart_.end() - 1);
    for (Index i = 0; i < n; ++i) order_[fill[cellOf[i]]++] = i;
}

}  // namespace msflow
