// Wetted area of every wall: the part of the wall that bounds the fluid domain. The domain is taken as the
// intersection of the inner half-spaces of all walls and of the balls' bounding box grown by two radii (the
// fluid is where the spheres are); each wall's own polygon (a facet's triangle, or a plane's trace) is clipped by the others.
// This is exact for convex cells (boxes, prisms, faceted cylinders); non-convex containers should pass
// their areas explicitly.
#pragma once
#include <vector>

#include "Walls.hpp"

namespace msflow {

using Polygon = std::vector<Vec3>;

// Keeps the part of a convex polygon with (y - point) . inward >= 0.
Polygon clipByHalfSpace(const Polygon& poly, const Vec3& point, const Vec3& inward);
double polygonArea(const Polygon& poly);

// inward[w]: the wall's normal oriented into the fluid (zero: the wall clips nothing).
void computeWettedAreas(const std::vector<Wall>& walls, const std::vector<Vec3>& inward, const std::vector<Vec3>& ballPos,
                        const std::vector<double>& radius, std::vector<double>& area);

}  // namespace msflow
