// Cavitation: the pore water takes no suction below its cavitation pressure.
//
// Pressures here are excess pressures, relative to the back pressure the specimen's water is held at, so real water
// cavitates at an excess pressure floor = cavitation pressure - back pressure (about -100 kPa with no back pressure
// applied: absolute zero is one atmosphere below it). A sphere whose fluid would be pulled below the floor holds its
// pressure at the floor and keeps the rest as vapour: what its pressure would lie below the floor, in Pa of its own
// fluid modulus. Compression, or fluid flowing in, fills the vapour first and raises the pressure only after, so a
// dilating dense specimen's mean effective stress is bounded by the back pressure plus the stresses the walls hold,
// as in laboratory tests where the water cavitates, while the fluid's volume stays accounted for.
#pragma once
#include <vector>

#include "Types.hpp"

namespace msflow {

struct Cavitation {
    // Per sphere: its vapour, as the pressure [Pa] its fluid would lie below the floor without it (>= 0).
    std::vector<double> vapour;

    // Holds every pressure at or above floor [Pa], carrying what lies below into vapour and taking from vapour
    // first what a sphere's pressure gained; returns the number of spheres at the floor with vapour.
    Index apply(double floor, std::vector<double>& pressure);
};

}  // namespace msflow
