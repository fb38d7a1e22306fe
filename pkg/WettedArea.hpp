// Wetted area of every wall: the part of the wall that bounds the fluid domain. The domain is taken as the
// intersection of the inner half-spaces of all walls and of the balls' bounding box grown by two radii (the
// fluid is where the spheres are); each wall's own polygon (a facet's triangle, or a plane's trace) is clipped by the others.
// This is exact for convex cells (boxes, prisms, faceted cylinders); non-convex containers should pass
// their areas explicitly.
#pragma once
#include <vector>

#include "Partition.hpp"
#include "Walls.hpp"

namespace msflow {

using Polygon = std::vector<Vec3>;

// Keeps the part of a convex polygon with (y - point) . inward >= 0.
Polygon clipByHalfSpace(const Polygon& poly, const Vec3& point, const Vec3& inward);
double polygonArea(const Polygon& poly);

// inward[w]: the wall's normal oriented into the fluid (zero: the wall clips nothing).
// part: the balls are part of a cell's (Partition.hpp), whose box is every core's.
void computeWettedAreas(const std::vector<Wall>& walls, const std::vector<Vec3>& inward, const std::vector<Vec3>& ballPos,
                        const std::vector<double>& radius, std::vector<double>& area, const Partition& part = wholeCell());

// The closed cell the walls bound around an interior point: each wall's polygon clipped by the others
// (planes oriented towards the point, facets too), its area, and the enclosed volume by the divergence
// theorem, V = 1/3 sum_w A_w h_w (h_w: the point's distance to wall w). Throws if the cell is open
// (a wall polygon reaching the clipping square's edge) or the point lies outside a wall.
struct CellGeometry {
    std::vector<double> area;
    std::vector<Vec3> inward;
    double volume = 0;
};
CellGeometry closedCellGeometry(const std::vector<Wall>& walls, const Vec3& interiorPoint);
}  // namespace msflow
