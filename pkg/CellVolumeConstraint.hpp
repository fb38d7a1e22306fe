// The cell-volume constraint: the pressure stage's correction for a cell closed by walls.
//
// Each sphere's pressure follows its own fitted strain, but the spheres overlap and those at the walls are fitted
// one-sidedly, so the volume-weighted mean of the spheres' strain increments is not the cell's volume change
// dV/V, and the mean pressure drifts from -Ew dV/V (doc/method.md, section 7). This stage shifts every pressure
// by one amount so that the strain term of the update changes the fluid content as dV/V says; Darcy's exchange
// (and what it lets out through drained walls) is kept as computed.
//   paper law:    the volume-weighted mean pressure moves by -Ew dV/V;
//   porosity law: the pore-volume-weighted mean moves by -(Ew / n) dV/V, n the cell's porosity (ball volume over
//                 the walls' polyhedron); the strain term was -(Ew / n_A) de_A, and Darcy conserves sum V_A n_A p_A.
// A uniform shift leaves every gradient as it was, so it changes no ball force of the consistent force model (the
// only model it applies to): the closed walls take shift x area (a drained wall's pressure is held).
#pragma once
#include <limits>
#include <vector>

#include "Parameters.hpp"
#include "Partition.hpp"
#include "SpatialOrder.hpp"
#include "Types.hpp"
#include "Walls.hpp"
#include "WettedArea.hpp"

namespace msflow {

struct CellVolumeConstraint {
    // The cell's volume at the last constrained update [m3]; NaN until the first (which only records it).
    double volume = std::numeric_limits<double>::quiet_NaN();

    // Shifts pressure and corrects wallForce for the walls at their current positions; returns the shift [Pa]
    // (0 when the walls close no cell, or at the first update). ballVolumeSum is sum r^3 [m3 / (4 pi / 3)].
    // part: the balls are part of the cell's (Partition.hpp); the sums over the cell are every core's.
    // Throws NumericalFailure when the shift is not finite. byCaller: the balls in the caller's order, which the
    // sums over them follow (SphereLinks::byCaller).
    double apply(const Parameters& params, const std::vector<Wall>& walls, const std::vector<Vec3>& pos,
                 const std::vector<Index>& byCaller, const std::vector<double>& radius, double ballVolumeSum,
                 const std::vector<double>& strainIncrement, const std::vector<double>& solidFraction,
                 std::vector<double>& pressure, std::vector<Vec3>& wallForce, const Partition& part = wholeCell());
    // The same shift of pressure alone, for a force stage that comes after it and gives the walls their share.
    double applyToPressures(const Parameters& params, const std::vector<Wall>& walls, const std::vector<Vec3>& pos,
                            const std::vector<Index>& byCaller, const std::vector<double>& radius, double ballVolumeSum,
                            const std::vector<double>& strainIncrement, const std::vector<double>& solidFraction,
                            std::vector<double>& pressure, const Partition& part = wholeCell());

private:
    struct Shift {
        double value = 0;  // [Pa]
        CellGeometry cell;
    };
    Shift shiftFor(const Parameters& params, const std::vector<Wall>& walls, const std::vector<Vec3>& pos,
                   const std::vector<Index>& byCaller, const std::vector<double>& radius, double ballVolumeSum,
                   const std::vector<double>& strainIncrement, const std::vector<double>& solidFraction, const Partition& part);
};

}  // namespace msflow
