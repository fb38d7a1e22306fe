// How much the disorder of a random sphere network lowers its permeability below the mean-field value.
//
// The mean-field correction makes sum_B w_AB d_AB^2 right on average, which would give the input
// permeability if a uniform gradient were an exact solution of the network. In a random network it is not:
// the pressure finds a lower-dissipation path (the mean field is Wiener's upper bound). The ratio is measured
// on the network itself, as in a permeameter: for each axis e, hold the linear field e.x on the balls touching
// the walls that face e, let all others relax to the network's own steady flow (conjugate gradients; walls
// along e are no-flux), and compare the dissipation sum w (dp)^2 with that of the linear field.
#pragma once
#include <vector>

#include "Membership.hpp"

namespace msflow {

struct HomogenizationResult {
    double ratio = 1;       // effective / mean-field conductivity of the network (<= 1)
    long iterations = 0;    // conjugate-gradient iterations, all three axes
    long freeSpheres = 0;   // spheres relaxed (not held on the boundary)
};

HomogenizationResult homogenizeNetwork(const SphereLinks& links, const std::vector<double>& weight, const std::vector<Vec3>& pos,
                                       const std::vector<double>& radius, const std::vector<Wall>& walls);

}  // namespace msflow
