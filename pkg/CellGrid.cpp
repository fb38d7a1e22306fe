#include "CellGrid.hpp"

#include <algorithm>
#include <cmath>

namespace msflow {

namespace {
double cellsFor(const Vec3& extent, double h) {
    double c = 1;
    for (int a = 0; a < 3; ++a) c *= std::floor(extent[a] / h) + 1;
    return c;
}
}  // namespace

void CellGrid::chooseBox(const std::vector<Vec3>& points, double cellSize) {
    const size_t n = points.size();
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
    if (n > 0) {
        lo = hi = points[0];
        for (const auto& p : points) {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
    }
    double h = (cellSize > 0 && std::isfinite(cellSize)) ? cellSize : 1.0;
    const double maxCells = std::max<double>(27, 2.0 * double(n));
    if (cellsFor((hi - lo).cwiseMax(Vec3::Constant(1e-300)), h) > maxCells && n > 100) {
        // The box of all points is too large for cells of this size: bound it by the 0.1 % and 99.9 % points
        // of each axis (plus a cell), so that stray points do not set the cost of everyone's search.
        const size_t k = n / 1000;
        coord_.resize(n);
        for (int a = 0; a < 3; ++a) {
            for (size_t i = 0; i < n; ++i) coord_[i] = points[i][a];
            std::nth_element(coord_.begin(), coord_.begin() + k, coord_.end());
            const double qlo = coord_[k];
            std::nth_element(coord_.begin(), coord_.end() - 1 - k, coord_.end());
            const double qhi = coord_[n - 1 - k];
            lo[a] = std::max(lo[a], qlo - h);
            hi[a] = std::min(hi[a], qhi + h);
        }
    }
    const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(1e-300));
    while (cellsFor(extent, h) > maxCells) h *= 1.25;  // a cloud sparse as a whole; terminates: h outgrows every extent
    lower_ = lo;
    invCell_ = 1.0 / h;
    cell_ = h;
    for (int a = 0; a < 3; ++a) dims_[a] = int(std::floor(extent[a] / h)) + 1;
}

void CellGrid::build(const std::vector<Vec3>& points, double cellSize) {
    const Index n = Index(points.size());
    chooseBox(points, cellSize);
    const Index cells = cellCount();
    cellStart_.assign(cells + 1, 0);
    cellOf_.resize(n);
    for (Index i = 0; i < n; ++i) {
        const Vec3& p = points[i];
        cellOf_[i] = (Index(cellCoord(p[2], 2)) * dims_[1] + cellCoord(p[1], 1)) * dims_[0] + cellCoord(p[0], 0);
        ++cellStart_[cellOf_[i] + 1];
    }
    for (Index c = 0; c < cells; ++c) cellStart_[c + 1] += cellStart_[c];
    order_.resize(n);
    fill_.assign(cellStart_.begin(), cellStart_.end() - 1);
    for (Index i = 0; i < n; ++i) order_[fill_[cellOf_[i]]++] = i;
}

}  // namespace msflow
