#include "CellVolumeConstraint.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "FluidCore.hpp"
#include "WettedArea.hpp"

namespace msflow {

namespace {
// A point inside the cell: the balls' centroid, or the walls' (inside a convex cell too).
Vec3 interiorPoint(const std::vector<Wall>& walls, const std::vector<Vec3>& pos, const std::vector<Index>& byCaller,
                   double count, const Partition& part) {
    Vec3 c = Vec3::Zero();
    if (count > 0) {
        const double w = 1.0 / count;
        forEachOwnedInCallerOrder(part, byCaller, Index(pos.size()), [&](Index a) { c += w * pos[a]; });
        std::vector<double> sum{c[0], c[1], c[2]};
        part.sum(sum);
        return Vec3(sum[0], sum[1], sum[2]);
    }
    for (const Wall& wall : walls) c += wall.position;
    return c / double(walls.size());
}

double cellPorosity(double ballVolumeSum, double volume) {
    return std::max(1.0 - 4.0 / 3.0 * M_PI * ballVolumeSum / volume, 0.01);
}
}  // namespace

CellVolumeConstraint::Shift CellVolumeConstraint::shiftFor(const Parameters& params, const std::vector<Wall>& walls,
                                                            const std::vector<Vec3>& pos, const std::vector<Index>& byCaller,
                                                            const std::vector<double>& radius, double ballVolumeSum,
                                                            const std::vector<double>& strainIncrement,
                                                            const std::vector<double>& solidFraction, const Partition& part) {
    Shift out;
    if (walls.empty()) return out;
    double count = double(pos.size());  // the cell's balls
    if (!part.whole()) {
        count = 0;
        forEachOwnedInCallerOrder(part, byCaller, Index(pos.size()), [&](Index) { count += 1; });
        count = part.sum(count);
    }
    try {
        out.cell = closedCellGeometry(walls, interiorPoint(walls, pos, byCaller, count, part));
    } catch (const std::invalid_argument&) {
        return out;  // an open cell has no volume to follow
    }
    const CellGeometry& cell = out.cell;
    const double previous = volume;
    volume = cell.volume;
    if (!std::isfinite(previous) || !(count > 0)) return out;
    const double strain = (cell.volume - previous) / previous;
    // sum w de over the balls, w = r^3 (each sphere's share of the mixture), and the porosity law's sum w n
    std::vector<double> sums{0.0, 0.0};
    forEachOwnedInCallerOrder(part, byCaller, Index(radius.size()), [&](Index i) {
        const double w = radius[i] * radius[i] * radius[i];
        sums[0] += w * strainIncrement[i];
        if (params.pressureLaw == PressureLawKind::Porosity) sums[1] += w * std::max(1.0 - solidFraction[i], 0.01);
    });
    part.sum(sums);
    const double weightedStrain = sums[0], weightedPorosity = sums[1];
    out.value = params.pressureLaw == PressureLawKind::Paper
                    ? -params.fluidModulus * (strain - weightedStrain / ballVolumeSum)
                    : -params.fluidModulus * (strain / cellPorosity(ballVolumeSum, cell.volume) - weightedStrain / weightedPorosity);
    if (!std::isfinite(out.value)) {
        std::ostringstream s;
        s << "msflow: non-finite pressure shift in the cell-volume constraint: the cell's volume went from " << previous
          << " to " << cell.volume << " m3. Likely cause: a diverging DEM state (check the DEM time step and the walls)";
        throw NumericalFailure(s.str());
    }
    return out;
}

double CellVolumeConstraint::apply(const Parameters& params, const std::vector<Wall>& walls, const std::vector<Vec3>& pos,
                                   const std::vector<Index>& byCaller, const std::vector<double>& radius, double ballVolumeSum,
                                   const std::vector<double>& strainIncrement, const std::vector<double>& solidFraction,
                                   std::vector<double>& pressure, std::vector<Vec3>& wallForce, const Partition& part) {
    const Shift s = shiftFor(params, walls, pos, byCaller, radius, ballVolumeSum, strainIncrement, solidFraction, part);
    if (s.value == 0) return 0;
    for (double& p : pressure) p += s.value;
    for (size_t w = 0; w < walls.size(); ++w)
        if (!walls[w].drained) wallForce[w] -= (s.value * s.cell.area[w]) * s.cell.inward[w];
    return s.value;
}

double CellVolumeConstraint::applyToPressures(const Parameters& params, const std::vector<Wall>& walls,
                                              const std::vector<Vec3>& pos, const std::vector<Index>& byCaller,
                                              const std::vector<double>& radius, double ballVolumeSum, const std::vector<double>& strainIncrement,
                                              const std::vector<double>& solidFraction, std::vector<double>& pressure,
                                              const Partition& part) {
    const double shift = shiftFor(params, walls, pos, byCaller, radius, ballVolumeSum, strainIncrement, solidFraction, part).value;
    for (double& p : pressure) p += shift;
    return shift;
}

}  // namespace msflow
