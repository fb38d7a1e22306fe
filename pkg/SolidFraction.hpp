// Solid volume fraction inside every measurement sphere: the lens volumes of the member balls over the part
// of the sphere that lies inside the walls. Used by the porosity-aware pressure law and to turn a ball's
// volume into its share of the mixture volume for the seepage force.
#pragma once
#include <vector>

#include "Membership.hpp"

namespace msflow {

// Volume of the intersection of two spheres of radii r1, r2 whose centres are d apart.
double lensVolume(double r1, double r2, double d);
// Volume of the cap cut from a sphere of radius r by a plane at distance d from its centre.
double capVolume(double r, double d);

void computeSolidFractions(const SphereLinks& links, const std::vector<double>& radius, const std::vector<double>& sphereRadius,
                           std::vector<double>& solidFraction);

}  // namespace msflow
